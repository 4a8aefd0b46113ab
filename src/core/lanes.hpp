#pragma once
// Four double lanes (GCC's vector extensions) for a point's x, y, z (the fourth lane zero):
// each lane does the scalar formula's operations in its order, so the results are the scalar
// ones bit for bit (no contraction: -ffp-contract=off), in a third to a half of the
// instructions. Used by the placement of clump spheres and the free spheres' kicks
// (integrate/); an x86-64-v3 clone does a lane set in one AVX2 instruction.
#include <cstdint>

// Inside talus' own translation units only: no ABI to keep (GCC warns for every function
// that passes one, and again where the clones are resolved).
#pragma GCC diagnostic ignored "-Wpsabi"

#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__)
#define TALUS_LANES4_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define TALUS_LANES4_CLONES
#endif

namespace talus {

using Lanes4 = double __attribute__((vector_size(32)));
using Lanes4i = std::int64_t __attribute__((vector_size(32)));

[[gnu::always_inline]] inline Lanes4 load3(const double* p) { return Lanes4{p[0], p[1], p[2], 0.0}; }
[[gnu::always_inline]] inline void store3(double* p, const Lanes4& v) {
  p[0] = v[0];
  p[1] = v[1];
  p[2] = v[2];
}

}  // namespace talus
