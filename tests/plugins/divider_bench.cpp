// What a division and a square root cost one at a time and in
// paired_math.hpp's array forms, in ns per value on this machine (the numbers
// quoted in paired_math.hpp and docs/plugins.md):
//   build/tests/plugins/divider_bench [REPETITIONS = 4000]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "paired_math.hpp"

namespace {

namespace detail = recoil::plugins::paired_math_detail;

// One at a time: the value through a register the compiler cannot see into,
// so that it does not vectorise the scalar loops.
#if defined(__x86_64__)
#define ONE_AT_A_TIME(x) asm volatile("" : "+x"(x))
#elif defined(__aarch64__)
#define ONE_AT_A_TIME(x) asm volatile("" : "+w"(x))
#else
#define ONE_AT_A_TIME(x) (void)0
#endif

constexpr size_t kValues = 4096;  // in L1, as a block of rows is

// ns per value of refilling the array and `pass`, the median of five runs.
template <typename F>
double timed(int repetitions, F&& pass) {
  std::vector<double> values(kValues), runs;
  for (int run = 0; run < 5; ++run) {
    const auto start = std::chrono::steady_clock::now();
    for (int r = 0; r < repetitions; ++r) {
      for (size_t i = 0; i < kValues; ++i) values[i] = 1.0 + 1e-3 * static_cast<double>(i);  // never denormal
      pass(values.data(), kValues);
      asm volatile("" : : "r"(values.data()) : "memory");  // keep the work
    }
    runs.push_back(std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - start).count() /
                   (static_cast<double>(repetitions) * kValues));
  }
  std::sort(runs.begin(), runs.end());
  return runs[2];
}

double fill_ns = 0;

template <typename F>
double ns_per_value(const char* name, int repetitions, F&& pass) {
  const double ns = timed(repetitions, pass) - fill_ns;
  std::printf("  %-34s %6.3f\n", name, ns);
  return ns;
}

}  // namespace

int main(int argc, char** argv) {
  const int repetitions = argc > 1 ? std::atoi(argv[1]) : 4000;
  if (repetitions <= 0) {
    std::fprintf(stderr, "usage: divider_bench [REPETITIONS > 0]\n");
    return 2;
  }
  std::printf("divider_bench: ns per value over %zu values, %d repetitions, median of 5 runs (refilling the array "
              "subtracted)\n",
              kValues, repetitions);
  const double d = 3.3;
  fill_ns = timed(repetitions, [](double*, size_t) {});
  ns_per_value("division, one at a time", repetitions, [&](double* v, size_t n) {
    for (size_t i = 0; i < n; ++i) {
      v[i] = v[i] / d;
      ONE_AT_A_TIME(v[i]);
    }
  });
  ns_per_value("division, pairs", repetitions, [&](double* v, size_t n) { detail::divide_from(v, 0, n, d); });
  ns_per_value("square root, one at a time", repetitions, [](double* v, size_t n) {
    for (size_t i = 0; i < n; ++i) {
      v[i] = std::sqrt(v[i]);
      ONE_AT_A_TIME(v[i]);
    }
  });
  ns_per_value("square root, pairs", repetitions, [](double* v, size_t n) { detail::square_root_from(v, 0, n); });
#if RECOIL_WIDE_DIVIDER
  if (__builtin_cpu_supports("avx2")) {
    ns_per_value("division, four (AVX2)", repetitions, [&](double* v, size_t n) { detail::divide_avx2(v, n, d); });
    ns_per_value("square root, four (AVX2)", repetitions, [](double* v, size_t n) { detail::square_root_avx2(v, n); });
  }
  if (__builtin_cpu_supports("avx512f")) {
    ns_per_value("division, eight (AVX-512)", repetitions, [&](double* v, size_t n) { detail::divide_avx512(v, n, d); });
    ns_per_value("square root, eight (AVX-512)", repetitions,
                 [](double* v, size_t n) { detail::square_root_avx512(v, n); });
  }
#endif
  return 0;
}
