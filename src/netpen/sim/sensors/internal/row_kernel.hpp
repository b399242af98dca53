#pragma once
// What every per-pixel row kernel of the camera renderer shares.
//
// Contract: NETPEN_VECTOR_CLONES, on the definition of a row kernel, makes x86-64 GCC build an SSE2
// and an AVX2 version and pick one at load time. AVX2 without FMA does the same IEEE operations on
// wider registers, so both versions give the same bytes. The kernels are branch-free loops over plain
// float arrays so that GCC vectorises them; the files that hold them are compiled with
// -fno-trapping-math -fno-math-errno (camera_sources.cmake), which lets GCC vectorise selects and
// square roots without changing a value. fast_floor is floor() for |x| < 2^31 without a libm call
// (x86-64's baseline has no SSE4.1 round).
// Not under ThreadSanitizer: the clones' ifunc resolver runs while the dynamic loader relocates the
// program, before the TSan runtime is set up, and its instrumented code crashed every TSan binary
// that links the renderer (`make tsan` stopped at the first test's listing).
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(__SANITIZE_THREAD__)
#define NETPEN_VECTOR_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define NETPEN_VECTOR_CLONES
#endif

namespace netpen::sim::internal {

inline float fast_floor(float x) {
  const float t = static_cast<float>(static_cast<int>(x));
  return t > x ? t - 1.0f : t;
}

}  // namespace netpen::sim::internal
