#pragma once
// C += alpha PᵀP on the lower triangle, by the AVX2 kernel where it applies (kernels.hpp), else by Eigen. The one
// dispatch for the learning step's rank updates (excitation memory, carc's Q). Internal header (not installed).
#include <Eigen/Core>

#include "kernels.hpp"
#include "rclrc/spatial/spatial.hpp"

namespace rclrc::kernels {

inline void rankUpdateLower(MatrixX& C, const Eigen::Ref<const MatrixX>& P, double alpha) noexcept {
  const int n = static_cast<int>(P.rows()), N = static_cast<int>(P.cols());
  if (syrkLowerApplies(n, N)) {
    const int ldp = static_cast<int>(P.outerStride()), ldc = static_cast<int>(C.outerStride());
    if (avx512())  // the same bits, 8 doubles per vector (issue #12: the largest part of a push)
      syrkLowerAvx512(N, n, alpha, P.data(), ldp, C.data(), ldc);
    else
      syrkLowerAvx2(N, n, alpha, P.data(), ldp, C.data(), ldc);
  } else {
    C.selfadjointView<Eigen::Lower>().rankUpdate(P.transpose(), alpha);
  }
}

}  // namespace rclrc::kernels
