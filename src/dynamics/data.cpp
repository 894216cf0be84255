#include "rclrc/dynamics/data.hpp"

#include "aba_kernel.hpp"

namespace rclrc {

Data::Data(const Model& model)
    : n(model.dof()),
      X_up(n),
      X_0i(n),
      S(n),
      S_unit(n, -1),
      v(n, Vec6::Zero()),
      u(n, Vec6::Zero()),
      ud(n, Vec6::Zero()),
      f(n, Vec6::Zero()),
      I_c(n, Vec10::Zero()),
      tau(VectorX::Zero(n)),
      friction(VectorX::Zero(n)),
      g(VectorX::Zero(n)),
      qdd(VectorX::Zero(n)),
      M(MatrixX::Zero(n, n)),
      C(MatrixX::Zero(n, n)),
      M_llt(n),
      J(6, n),
      IA(n, Mat6::Zero()),
      pA(n, Vec6::Zero()),
      U(n, Vec6::Zero()),
      c(n, Vec6::Zero()),
      D(VectorX::Zero(n)),
      D_inv(VectorX::Zero(n)),
      uu(VectorX::Zero(n)),
      aba_scratch(VectorX::Zero(aba::kScratchPerBody * n + 4)),  // + 4: room to align it to 32 bytes
      aba_in(VectorX::Zero(12 * n)),
      tmp_n(VectorX::Zero(n)),
      unit_n(VectorX::Zero(n)) {
  for (int i = 0; i < n; ++i) {
    S[i] = model.joints[i].motionAxis();
    for (int k = 0; k < 6; ++k)
      if (S[i] == Vec6::Unit(k)) S_unit[i] = k;
  }
  J.setZero();
  // LLT(n) only reserves storage and leaves its ComputationInfo uninitialized, which copying or moving Data
  // then reads (UBSan: invalid enum load). Factoring I gives it a defined state.
  M_llt.compute(MatrixX::Identity(n, n));
}

}  // namespace rclrc
