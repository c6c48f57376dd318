// Vector math for the inner loops: glibc's libmvec provides SIMD variants of log,
// exp and expm1 (within 4 ulp), but <math.h> declares them only under -ffast-math.
// Declaring them here, with -fno-math-errno, lets `#pragma omp simd` loops call
// _ZGVeN8v_log (AVX-512), _ZGVdN4v_log (AVX2) and friends instead of the scalar function.
//
// Determinism: the vector and scalar variants may differ in the last bit, so a loop
// that uses them must give every particle the same code path, whatever the thread
// split: see kSimdLanes and for_each_block in integrator.cpp.
#pragma once
#include <cmath>
#include <cstddef>

extern "C" {
#pragma omp declare simd notinbranch
extern double log(double) noexcept;
#pragma omp declare simd notinbranch
extern double exp(double) noexcept;
#pragma omp declare simd notinbranch
extern double expm1(double) noexcept;
}

namespace bedload {

// Doubles per vector register of the build's instruction set: the kernels' simdlen, and
// the width of the padded last block. (GCC 12 does not vectorise the kernels for the
// portable x86-64-v2 build at all: there they call the scalar log, docs/build.md.)
#if defined(__AVX512F__)
inline constexpr std::size_t kSimdLanes = 8;
#elif defined(__AVX__)
inline constexpr std::size_t kSimdLanes = 4;
#else
inline constexpr std::size_t kSimdLanes = 2;
#endif

}  // namespace bedload
