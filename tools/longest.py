#!/usr/bin/python3
"""The longest source files and functions of a tree (a heuristic brace matcher, no parser):
`tools/longest.py SRC_DIR [N]` prints two Markdown tables. Functions are bodies opened by a
line ending in `{` whose text has `(` and no `=`, `class`, `struct`, `namespace`, `enum`,
control keyword or lambda arrow; data tables (brace initialisers) are not functions."""
import os, re, sys

root = sys.argv[1]
n = int(sys.argv[2]) if len(sys.argv) > 2 else 10
files, funcs = [], []
skip = re.compile(r"^\s*(if|for|while|switch|do|else|try|catch|namespace|class|struct|enum|union|extern)\b|=\s*\[|\]\s*\(|->\s*\S+\s*\{$|=\s*\{?$")
for dp, _, fs in os.walk(root):
    for f in fs:
        if not f.endswith((".cpp", ".hpp")):
            continue
        p = os.path.join(dp, f)
        lines = open(p, encoding="utf-8", errors="replace").read().split("\n")
        files.append((len(lines), os.path.relpath(p, root)))
        k = 0
        while k < len(lines):
            l = lines[k]
            head = l.rstrip()
            if head.endswith("{") and "(" in head and not skip.search(head) and not head.lstrip().startswith(("//", "#", "[&", "[=")):
                # the name: the word before the first '(' of this line or the line the signature starts on
                sig = head
                j = k
                while "(" not in lines[j] and j > 0:
                    j -= 1
                m = re.search(r"([A-Za-z_][A-Za-z_0-9:~<>]*)\s*\(", lines[j] if "(" in lines[j] else sig)
                name = m.group(1) if m else "?"
                depth, e = 0, k
                while e < len(lines):
                    s = re.sub(r'"(\\.|[^"\\])*"', '""', re.sub(r"'(\\.|[^'\\])'", "''", lines[e].split("//")[0]))
                    depth += s.count("{") - s.count("}")
                    if depth <= 0 and e >= k:
                        break
                    e += 1
                funcs.append((e - k + 1, name, os.path.relpath(p, root)))
                k = e + 1
                continue
            k += 1
files.sort(reverse=True)
funcs.sort(reverse=True)
print("| file | lines |\n|---|---|")
for c, p in files[:n]:
    print(f"| {p} | {c} |")
print("\n| function | file | lines |\n|---|---|---|")
for c, name, p in funcs[:n]:
    print(f"| {name} | {p} | {c} |")
print(f"\nfunctions over 100 lines: {sum(1 for c, _, _ in funcs if c > 100)}")
