#pragma once
// C += alpha PᵀP on the lower triangle, by the AVX2 kernel where it applies (kernels.hpp), else by Eigen. The one
// dispatch for the learning step's rank updates (excitation memory, carc's Q), and for its matrix-vector
// products A x (the step's Y Ŵ, the memory's Φ_f x). Internal header (not installed).
#include <Eigen/Core>
#include <cassert>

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

/// True when rankUpdateLowerAndProduct takes the AVX-512 rank update for n × N (and so takes a row scale).
/// The kernel's order is that of Eigen's 2-double packets (SSE2, the portable build); a build whose Eigen
/// uses wider packets (the native one) keeps Eigen's product. For N = 1 Eigen computes a dot product, in
/// another order.
inline bool rankUpdateAndProductFused(int n, int N) noexcept {
  constexpr bool sse2_packets = Eigen::internal::packet_traits<double>::size == 2;
  return sse2_packets && syrkLowerApplies(n, N) && avx512() && N > 1;
}

/// rankUpdateLower(C, P, alpha), and c += alpha Pᵀτ with the bits of Eigen's `c.noalias() += alpha * (P.transpose()
/// * tau)`: by the AVX-512 rank update from its own transposed P where it applies (the excitation memory's push,
/// issue #12), else by the two. row_scale (n, only where rankUpdateAndProductFused): P and τ taken as D P,
/// D τ with D = diag(row_scale), bit for bit as that scaled copy (the memory's weighted rows).
inline void rankUpdateLowerAndProduct(MatrixX& C, const Eigen::Ref<const MatrixX>& P, double alpha,
                                      const Eigen::Ref<const VectorX>& tau, VectorX& c,
                                      const double* row_scale = nullptr) noexcept {
  const int n = static_cast<int>(P.rows()), N = static_cast<int>(P.cols());
  if (rankUpdateAndProductFused(n, N) && tau.size() == n && c.size() == N) {
    syrkLowerAvx512(N, n, alpha, P.data(), static_cast<int>(P.outerStride()), C.data(),
                    static_cast<int>(C.outerStride()), tau.data(), c.data(), row_scale);
  } else {
    assert(!row_scale);  // the caller passes a scaled copy where the fused kernel does not apply
    rankUpdateLower(C, P, alpha);
    c.noalias() += alpha * (P.transpose() * tau);
  }
}

/// y ← y + A x (accumulate) or y ← A x, with the bits of Eigen's `y.noalias() (+)= A * x`: by
/// kernels::gemvColMajor (Eigen's order, several doubles per vector), or by Eigen itself for one row, which
/// Eigen computes as a dot product in another order. y: A.rows() contiguous doubles.
template <class Out>
inline void gemv(const Eigen::Ref<const MatrixX>& A, const VectorX& x, Out&& y, bool accumulate) noexcept {
  assert(x.size() == A.cols() && y.size() == A.rows() && y.innerStride() == 1);
  if (A.rows() == 1) {
    if (accumulate) y.noalias() += A * x;
    else y.noalias() = A * x;
    return;
  }
  gemvColMajor(static_cast<int>(A.rows()), static_cast<int>(A.cols()), A.data(), static_cast<int>(A.outerStride()),
               x.data(), y.data(), accumulate);
}

}  // namespace rclrc::kernels
