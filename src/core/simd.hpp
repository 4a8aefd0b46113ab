#pragma once
// Whether this CPU runs the vectorised block kernels (contact blocks, body rotations) with
// AVX-512. Their baseline builds are no faster than the scalar paths (GCC does not vectorise
// their selects well for SSE2/AVX2), so callers take the scalar path where this is false.
namespace talus {

inline bool cpu_has_avx512() {
#if defined(__GNUC__) && defined(__x86_64__)
  static const bool yes = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
                          __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512bw") &&
                          __builtin_cpu_supports("avx512cd");
  return yes;
#else
  return false;
#endif
}

}  // namespace talus
