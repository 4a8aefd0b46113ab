#include "scenario/load.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/error.hpp"
#include "core/input_file.hpp"
#include "scenario/cross_check.hpp"
#include "scenario/extract.hpp"
#include "scenario/schema.hpp"
#include "scenario/validate.hpp"

namespace talus {
namespace {

void apply_override(toml::table& root, const std::string& spec, std::vector<std::string>& errors) {
  const auto eq = spec.find('=');
  if (eq == std::string::npos || eq == 0) {
    errors.push_back(fmt::format("error: --set '{}': expected key=value, e.g. --set time.dt_s=1e-6", spec));
    return;
  }
  const std::string key = spec.substr(0, eq), value = spec.substr(eq + 1);
  std::vector<std::string> tokens;
  {
    std::string cur;
    for (char ch : key) {
      if (ch == '.' || ch == '[') {
        if (!cur.empty()) tokens.push_back(cur);
        cur.clear();
      } else if (ch != ']') {
        cur += ch;
      }
    }
    if (!cur.empty()) tokens.push_back(cur);
  }
  toml::node* node = &root;
  for (std::size_t i = 0; i + 1 < tokens.size(); ++i) {
    const std::string& t = tokens[i];
    const bool is_index = !t.empty() && std::all_of(t.begin(), t.end(), ::isdigit);
    if (is_index) {
      auto* arr = node->as_array();
      // More digits than any array has elements: no element (std::stoul would throw past InputError).
      const std::size_t idx = t.size() > 9 ? std::numeric_limits<std::size_t>::max() : std::stoul(t);
      if (!arr || idx >= arr->size()) {
        errors.push_back(fmt::format("error: --set '{}': '{}' has no element {}", spec,
                                     i ? tokens[i - 1] : key, t));
        return;
      }
      node = arr->get(idx);
    } else {
      auto* tbl = node->as_table();
      if (!tbl) {
        errors.push_back(fmt::format("error: --set '{}': '{}' is not a table", spec, t));
        return;
      }
      if (!tbl->contains(t)) tbl->insert(t, toml::table{});
      node = tbl->get(t);
    }
  }
  auto* tbl = node->as_table();
  if (!tbl || tokens.empty()) {
    errors.push_back(fmt::format("error: --set '{}': cannot set this key", spec));
    return;
  }
  // Parsed without a file name, so messages about this value say "--set".
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + value);
  } catch (const toml::parse_error&) {
    parsed = toml::table{{"v", value}};  // a bare word is a string
  }
  tbl->insert_or_assign(tokens.back(), *parsed.get("v"));
}

// toml++ nests a table per dotted key part by recursion: a key of 50,000 parts overflows the
// stack. Values it limits itself (TOML_MAX_NESTED_VALUES); keys are checked here first: at most
// kMaxKeyParts parts in a key or a table header, counted outside strings and comments.
constexpr int kMaxKeyParts = 32;
void check_key_depth(const std::string& text, const std::string& name) {
  int line = 1, parts = 1, depth = 0;  // depth: inside [ ] or { } of a value (after '=')
  bool in_key = true, comment = false;
  char quote = 0;
  for (std::size_t k = 0; k < text.size(); ++k) {
    const char c = text[k];
    if (c == '\n') {
      ++line, comment = false;
      if (!quote && depth == 0) in_key = true, parts = 1;
      continue;
    }
    if (comment) continue;
    if (quote) {
      if (c == '\\' && quote == '"') ++k;
      else if (c == quote) quote = 0;
      continue;
    }
    if (c == '"' || c == '\'') quote = c;
    else if (c == '#') comment = true;
    else if (c == '=' && depth == 0) in_key = false;
    else if (!in_key && (c == '[' || c == '{')) ++depth;
    else if (!in_key && (c == ']' || c == '}')) depth = std::max(0, depth - 1);
    else if (in_key && c == '.' && ++parts > kMaxKeyParts)
      throw InputError(fmt::format("error: {}:{}: a key or table name of more than {} dotted parts; a scenario's keys "
                                   "have at most four (docs/scenario.md)", name, line, kMaxKeyParts));
    if (!in_key && depth == 0 && c == '{') in_key = false;
  }
}

toml::table parse_scenario_text(const std::string& text, const std::string& name) {
  check_key_depth(text, name);
  try {
    return toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("error: {}:{}:{}: TOML syntax error: {}", name,
                                 e.source().begin.line, e.source().begin.column, e.description()));
  }
}

// cited_by: where the file is named (an `extends` line), or empty for the scenario itself.
std::string read_scenario_text(const std::string& path, const std::string& cited_by = "") {
  static constexpr InputFileKind kScenario{"a scenario, a TOML text file", 16 * kMiB,
                                           "a scenario is a few kilobytes (particles go in a CSV: particles.csv)"};
  return read_input_file(path, kScenario, cited_by);
}

// The child's keys over the base's: tables merge key by key, arrays of tables element by
// element (the child's [[insert]] changes the base's first insert), anything else is replaced.
// Nodes are moved, so each keeps the file and line it came from.
void merge_into(toml::table& base, toml::table& child) {
  for (auto& [k, node] : child) {
    toml::node* b = base.get(k);
    if (b && b->is_table() && node.is_table()) {
      merge_into(*b->as_table(), *node.as_table());
    } else if (b && b->is_array_of_tables() && node.is_array_of_tables()) {
      toml::array& ba = *b->as_array();
      toml::array& ca = *node.as_array();
      for (std::size_t i = 0; i < ca.size(); ++i) {
        if (i < ba.size()) merge_into(*ba[i].as_table(), *ca[i].as_table());
        else ba.push_back(std::move(*ca[i].as_table()));
      }
    } else {
      base.insert_or_assign(k, std::move(node));
    }
  }
}

// `extends = "base.toml"`: the scenario is the base file with this file's keys over it.
void resolve_extends(toml::table& root, const std::string& file, std::vector<std::string> chain) {
  const toml::node* e = root.get("extends");
  if (!e) return;
  const std::string here = e->source().path && e->source().path->size()
                               ? fmt::format("{}:{}", *e->source().path, e->source().begin.line)
                               : file;
  if (!e->is_string())
    throw InputError(fmt::format("error: {}: extends: expected the base scenario's file name (a string)", here));
  const std::string base_file = relative_to_source(e, file, **e->as_string());
  // The error_code forms: a name too long for the file system is an input error, not a throw.
  std::error_code ec;
  chain.push_back(std::filesystem::weakly_canonical(file.empty() ? "." : file, ec).string());
  const std::string canon = std::filesystem::weakly_canonical(base_file, ec).string();
  if (ec)
    throw InputError(fmt::format("error: {}: extends: {}: {}", here, base_file.substr(0, 200), ec.message()));
  if (std::find(chain.begin(), chain.end(), canon) != chain.end())
    throw InputError(fmt::format("error: {}: extends: {} extends itself (through a loop of extends)", here, base_file));
  if (chain.size() > 16)
    throw InputError(fmt::format("error: {}: extends: more than 16 files deep", here));
  toml::table base = parse_scenario_text(read_scenario_text(base_file, here + ": extends"), base_file);
  resolve_extends(base, base_file, chain);
  root.erase("extends");
  merge_into(base, root);
  root = std::move(base);
}

Scenario load(toml::table root, const std::string& file, const std::vector<std::string>& overrides) {
  std::vector<std::string> errors;
  resolve_extends(root, file, {});
  for (const auto& o : overrides) apply_override(root, o, errors);
  if (!errors.empty()) throw InputError(errors);
  Checker ck(file);
  ck.walk_table(root, "", "");
  if (!ck.errors.empty()) throw InputError(ck.errors);
  Scenario s = extract(root, file, errors, ck);
  s.resolved = std::move(root);
  cross_check(s, errors);
  if (!errors.empty()) throw InputError(errors);
  return s;
}

}  // namespace

Scenario load_scenario_string(const std::string& text, const std::string& name,
                              const std::vector<std::string>& overrides) {
  return load(parse_scenario_text(text, name), name, overrides);
}

Scenario load_scenario_file(const std::string& path, const std::vector<std::string>& overrides) {
  return load_scenario_string(read_scenario_text(path), path, overrides);
}

}  // namespace talus
