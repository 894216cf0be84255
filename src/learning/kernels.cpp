#include "kernels.hpp"

#include <cstdlib>
#include <cstring>

namespace rclrc::kernels {
namespace {
bool choose() noexcept {
#if defined(RCLRC_AVX2_KERNELS)
  const char* env = std::getenv("RCLRC_SIMD");  // at library load, never in a control step
  if (env && std::strcmp(env, "generic") == 0) return false;
  __builtin_cpu_init();  // required before __builtin_cpu_supports in a static initializer
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
  return false;
#endif
}
const bool kAvx2 = choose();
bool choose512() noexcept {
#if defined(RCLRC_AVX512_KERNELS)
  const char* env = std::getenv("RCLRC_SIMD");  // "avx2": the AVX2 kernels alone
  if (!kAvx2 || (env && std::strcmp(env, "avx2") == 0)) return false;
  return __builtin_cpu_supports("avx512f");
#else
  return false;
#endif
}
const bool kAvx512 = choose512();
}  // namespace

bool avx2() noexcept {
  return kAvx2;
}
bool avx512() noexcept {
  return kAvx512;
}
const char* variant() noexcept {
  return kAvx512 ? "avx512f+avx2+fma" : kAvx2 ? "avx2+fma" : "generic";
}


void compensatedShiftGeneric(int m, double* s, double* e, double* se, double* slot, double* block,
                             bool remove) noexcept {
  auto add = [](double& sk, double& ek, double x) {  // Knuth's branch-free TwoSum: the exact rounding error
    const double t = sk + x;
    const double bp = t - sk;
    ek += (sk - (t - bp)) + (x - bp);
    sk = t;
  };
  for (int k = 0; k < m; ++k) {
    if (remove) add(s[k], e[k], -slot[k]);
    add(s[k], e[k], block[k]);
    slot[k] = block[k];
    block[k] = 0.0;
    se[k] = s[k] + e[k];
  }
}

#if !defined(RCLRC_AVX2_KERNELS)
// Never called: avx2() is false.
void syrkLowerAvx2(int, int, double, const double*, int, double*, int) noexcept {}
void cholSolveAvx2(int, const double*, int, const double*, double*) noexcept {}
void lowerInverseColumnsAvx2(int, const double*, int, const double*, int, int, double*, int) noexcept {}
void lowerInverseSolveAvx2(int, const double*, int, double*) noexcept {}
void cholPanelUpdateAvx2(int, int, int, double*, int) noexcept {}
void cholPanelSolveAvx2(int, int, int, double*, int) noexcept {}
void compensatedShiftAvx2(int, double*, double*, double*, double*, double*, bool) noexcept {}
void symvLowerAvx2(int, const double*, int, const double*, double*) noexcept {}
#endif
#if !defined(RCLRC_AVX512_KERNELS)
void syrkLowerAvx512(int, int, double, const double*, int, double*, int) noexcept {}  // never called
#endif

}  // namespace rclrc::kernels
