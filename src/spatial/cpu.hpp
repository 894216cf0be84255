#pragma once
// The CPU's vector extensions, read once at library load, for the runtime-dispatched kernels of every layer
// (the articulated-body pass of dynamics/, the learning kernels of learning/kernels.hpp). Internal header (not
// installed); in the lowest layer, since each layer above dispatches on it.
namespace rclrc::cpu {

/// True when the AVX2 + FMA kernels are compiled in (RCLRC_SIMD_DISPATCH) and the CPU has them, and the
/// environment variable RCLRC_SIMD is not "generic". Deterministic for one build on one machine.
bool avx2() noexcept;
/// True when, in addition, the AVX-512F kernels are compiled in and the CPU has AVX-512F, and RCLRC_SIMD is not
/// "avx2" (nor "generic").
bool avx512() noexcept;
/// "avx512f+avx2+fma", "avx2+fma" or "generic": what avx2() and avx512() chose.
const char* variant() noexcept;

}  // namespace rclrc::cpu
