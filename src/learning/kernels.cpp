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
}  // namespace

bool avx2() noexcept {
  return kAvx2;
}
const char* variant() noexcept {
  return kAvx2 ? "avx2+fma" : "generic";
}

#if !defined(RCLRC_AVX2_KERNELS)
// Never called: avx2() is false.
void syrkLowerAvx2(int, int, double, const double*, int, double*, int) noexcept {}
void cholSolveAvx2(int, const double*, int, double*) noexcept {}
void cholPanelUpdateAvx2(int, int, int, double*, int) noexcept {}
void cholPanelSolveAvx2(int, int, int, double*, int) noexcept {}
#endif

}  // namespace rclrc::kernels
