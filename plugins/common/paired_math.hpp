// Divisions and square roots several at a time: the IEEE correctly rounded
// results, the same bits as a / b and std::sqrt(x) one at a time
// (hot_loop_arithmetic_test.cpp checks it), at a fraction of the divider's
// time. The divider was the largest share of the first-party plugins' cost
// per step in a profile of `recoil bench`. Measured here (AMD EPYC, Zen 5;
// build/tests/plugins/divider_bench), per value: a division 1.10 ns one at a
// time, 0.55 two at a time, 0.27–0.28 four or eight; a square root 2.1, 1.03,
// 0.51 and 0.26.
//
// - divide() and square_root(): two values (SSE2 on x86-64, NEON on AArch64;
//   two scalar operations elsewhere);
// - divide_all(), reciprocal_all() and square_root_all(): a whole array, eight or four at a
//   time where the processor has AVX-512 or AVX2 (chosen at run time, so one
//   build runs everywhere), else two at a time.
#pragma once

#include <cmath>
#include <cstddef>

#if defined(__SSE2__)
#include <emmintrin.h>
#elif defined(__aarch64__)
#include <arm_neon.h>
#endif
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define RECOIL_WIDE_DIVIDER 1
#endif

namespace recoil::plugins {

struct DoublePair {
  double first, second;
};

inline DoublePair divide(DoublePair numerator, DoublePair denominator) {
#if defined(__SSE2__)
  const __m128d q = _mm_div_pd(_mm_set_pd(numerator.second, numerator.first),
                               _mm_set_pd(denominator.second, denominator.first));
  DoublePair out;
  _mm_storel_pd(&out.first, q);
  _mm_storeh_pd(&out.second, q);
  return out;
#elif defined(__aarch64__)
  const float64x2_t q = vdivq_f64(float64x2_t{numerator.first, numerator.second},
                                  float64x2_t{denominator.first, denominator.second});
  return {vgetq_lane_f64(q, 0), vgetq_lane_f64(q, 1)};
#else
  return {numerator.first / denominator.first, numerator.second / denominator.second};
#endif
}

// A negative or NaN input gives NaN, as std::sqrt does (without setting errno).
inline DoublePair square_root(DoublePair x) {
#if defined(__SSE2__)
  const __m128d r = _mm_sqrt_pd(_mm_set_pd(x.second, x.first));
  DoublePair out;
  _mm_storel_pd(&out.first, r);
  _mm_storeh_pd(&out.second, r);
  return out;
#elif defined(__aarch64__)
  const float64x2_t r = vsqrtq_f64(float64x2_t{x.first, x.second});
  return {vgetq_lane_f64(r, 0), vgetq_lane_f64(r, 1)};
#else
  return {std::sqrt(x.first), std::sqrt(x.second)};
#endif
}

namespace paired_math_detail {

// The tail (and every value without SIMD): pairs, then one.
inline void divide_from(double* values, size_t i, size_t n, double divisor) {
  for (; i + 1 < n; i += 2) {
    const DoublePair q = divide({values[i], values[i + 1]}, {divisor, divisor});
    values[i] = q.first;
    values[i + 1] = q.second;
  }
  if (i < n) values[i] = values[i] / divisor;
}
inline void square_root_from(double* values, size_t i, size_t n) {
  for (; i + 1 < n; i += 2) {
    const DoublePair r = square_root({values[i], values[i + 1]});
    values[i] = r.first;
    values[i + 1] = r.second;
  }
  if (i < n) values[i] = std::sqrt(values[i]);
}

inline void reciprocal_from(double* values, size_t i, size_t n) {
  for (; i + 1 < n; i += 2) {
    const DoublePair q = divide({1.0, 1.0}, {values[i], values[i + 1]});
    values[i] = q.first;
    values[i + 1] = q.second;
  }
  if (i < n) values[i] = 1.0 / values[i];
}

#if RECOIL_WIDE_DIVIDER
__attribute__((target("avx512f"))) inline void reciprocal_avx512(double* values, size_t n) {
  const __m512d one = _mm512_set1_pd(1.0);
  size_t i = 0;
  for (; i + 8 <= n; i += 8) _mm512_storeu_pd(values + i, _mm512_div_pd(one, _mm512_loadu_pd(values + i)));
  reciprocal_from(values, i, n);
}
__attribute__((target("avx2"))) inline void reciprocal_avx2(double* values, size_t n) {
  const __m256d one = _mm256_set1_pd(1.0);
  size_t i = 0;
  for (; i + 4 <= n; i += 4) _mm256_storeu_pd(values + i, _mm256_div_pd(one, _mm256_loadu_pd(values + i)));
  reciprocal_from(values, i, n);
}
__attribute__((target("avx512f"))) inline void divide_avx512(double* values, size_t n, double divisor) {
  const __m512d d = _mm512_set1_pd(divisor);
  size_t i = 0;
  for (; i + 8 <= n; i += 8) _mm512_storeu_pd(values + i, _mm512_div_pd(_mm512_loadu_pd(values + i), d));
  divide_from(values, i, n, divisor);
}
__attribute__((target("avx2"))) inline void divide_avx2(double* values, size_t n, double divisor) {
  const __m256d d = _mm256_set1_pd(divisor);
  size_t i = 0;
  for (; i + 4 <= n; i += 4) _mm256_storeu_pd(values + i, _mm256_div_pd(_mm256_loadu_pd(values + i), d));
  divide_from(values, i, n, divisor);
}
__attribute__((target("avx512f"))) inline void square_root_avx512(double* values, size_t n) {
  size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    const __m512d x = _mm512_loadu_pd(values + i);
    // The masked form with every lane set: _mm512_sqrt_pd's undefined source
    // trips GCC 12's -Wmaybe-uninitialized.
    _mm512_storeu_pd(values + i, _mm512_mask_sqrt_pd(x, 0xFF, x));
  }
  square_root_from(values, i, n);
}
__attribute__((target("avx2"))) inline void square_root_avx2(double* values, size_t n) {
  size_t i = 0;
  for (; i + 4 <= n; i += 4) _mm256_storeu_pd(values + i, _mm256_sqrt_pd(_mm256_loadu_pd(values + i)));
  square_root_from(values, i, n);
}

enum class Width { pairs, avx2, avx512 };
inline Width widest() {
  static const Width width = __builtin_cpu_supports("avx512f") ? Width::avx512
                             : __builtin_cpu_supports("avx2")  ? Width::avx2
                                                               : Width::pairs;
  return width;
}
#endif

}  // namespace paired_math_detail

// values[i] /= divisor for i < n.
inline void divide_all(double* values, size_t n, double divisor) {
#if RECOIL_WIDE_DIVIDER
  using namespace paired_math_detail;
  switch (widest()) {
    case Width::avx512: return divide_avx512(values, n, divisor);
    case Width::avx2: return divide_avx2(values, n, divisor);
    case Width::pairs: break;
  }
#endif
  paired_math_detail::divide_from(values, 0, n, divisor);
}

// values[i] = 1 / values[i] for i < n.
inline void reciprocal_all(double* values, size_t n) {
#if RECOIL_WIDE_DIVIDER
  using namespace paired_math_detail;
  switch (widest()) {
    case Width::avx512: return reciprocal_avx512(values, n);
    case Width::avx2: return reciprocal_avx2(values, n);
    case Width::pairs: break;
  }
#endif
  paired_math_detail::reciprocal_from(values, 0, n);
}

// values[i] = sqrt(values[i]) for i < n (NaN for a negative value).
inline void square_root_all(double* values, size_t n) {
#if RECOIL_WIDE_DIVIDER
  using namespace paired_math_detail;
  switch (widest()) {
    case Width::avx512: return square_root_avx512(values, n);
    case Width::avx2: return square_root_avx2(values, n);
    case Width::pairs: break;
  }
#endif
  paired_math_detail::square_root_from(values, 0, n);
}

}  // namespace recoil::plugins
