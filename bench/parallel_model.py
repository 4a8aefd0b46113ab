#!/usr/bin/env python3
"""The model of docs/parallel.md: the time of one step of N spheres on P ranks of T cores.

    t(P) = (N / (P T)) s (1 + g) + R a log2(P) + 4 (a + 72 n_face / B)

s, the time per sphere-step on one core (builds included), and the face's ghosts n_face are
measured here (examples/10_field_slope over 2 ranks); a and B are stated interconnect
constants, not measured. Prints the table docs/parallel.md shows.
"""
import math

S_NS = 48.0        # ns per sphere-step on one core, builds included (field example, 2 ranks)
G = 0.09           # ghosts' share of a rank's work inside a chain (two faces of the field example's 4 %)
N_FACE = 2412      # spheres within one cell of a face (the field example's ghosts on 2 ranks)
REDUCTIONS = 2     # a step: deep overlaps; non-finite forces with the rebuild decision
A_US = 2.0         # latency of a message or a reduction round, InfiniBand HDR (stated)
B_GBPS = 12.0      # bandwidth between machines (stated)
T = 32             # cores a rank, as threads


def step_ms(n, p):
    compute = n / (p * T) * S_NS * 1e-9 * (1 + G)
    reductions = REDUCTIONS * A_US * 1e-6 * math.log2(p)
    exchange = 4 * (A_US * 1e-6 + 72 * N_FACE / (B_GBPS * 1e9))
    return compute * 1e3, (reductions + exchange) * 1e6, (compute + reductions + exchange) * 1e3


print("| spheres | ranks | spheres a rank | compute | reductions + exchange | step | efficiency |")
print("|---|---|---|---|---|---|---|")
for n in (1e6, 1e7):
    for p in (10, 100, 1000):
        c, comm_us, t = step_ms(n, p)
        ideal = n / (p * T) * S_NS * 1e-6
        print(f"| {n:.0e} | {p} | {int(n / p):,} | {c:.3f} ms | {comm_us:.0f} µs | {t:.3f} ms | {ideal / t:.2f} |")
