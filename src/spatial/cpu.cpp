#include "cpu.hpp"

#include <cstdlib>
#include <cstring>

namespace rclrc::cpu {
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

}  // namespace rclrc::cpu
