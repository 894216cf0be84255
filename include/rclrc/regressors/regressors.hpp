#pragma once
// Linear-in-parameter regressors, computed recursively in O(n²) (NOTES §3). Layout: n × 10n, column
// 10(i-1)+l holds parameter l of W_i (docs/notation.md); a model with armature has n more columns, 10n + j
// for I_a,j (Φ: ζ̇_j in row j, Φ1: q̇_j, Φ2 and Φ_G: zero), P = Model::numInertialParameters() in all. Results go to RegressorData; nothing allocates after
// RegressorData(model).
#include <vector>

#include "rclrc/model/model.hpp"

namespace rclrc {

struct RegressorData {
  explicit RegressorData(const Model& model);

  int n = 0;
  int n_a = 0;       ///< armature columns (n or 0), after the 10n link columns
  MatrixX Y;         ///< Slotine–Li regressor Φ(q, q̇, ζ, ζ̇): Φ W = M ζ̇ + C ζ + G (n × 10n)
  MatrixX Y1;        ///< momentum regressor Φ1(q, q̇): Φ1 W = M q̇ (n × 10n)
  MatrixX Y2;        ///< Φ2(q, q̇): Φ2 W = Cᵀ q̇ (n × 10n)
  MatrixX YG;        ///< gravity regressor Φ_G(q): Φ_G W = G (n × 10n)
  MatrixX Yfric;     ///< friction regressor [diag(q̇), diag(s(q̇)), I] (n × 3n)
  // Workspace.
  std::vector<Transform> X_up;
  std::vector<Vec6> S, v, u, ud, ag;
  /// The carried axes, one row per joint k (rows padded to a multiple of 4: whole vectors of lanes): columns
  /// 0–5 hold s_k carried up to the current body i, 6–11 hold v_k × s_k likewise.
  MatrixX axes;
  /// controlProducts(): π = P_m W in standard columns (10n) and the rotors' (n_a), the AVX2 pass's scratch, the
  /// bodies' row sums (products_kernel.hpp's layout) and s_iᵀ of the subtree forces; the portable pass's carried
  /// sums z_i and body forces.
  VectorX pi, pi_arm, sl_scratch, rows, tau_body;
  std::vector<Vec6> z, f;
};

/// Φ(q, q̇, ζ, ζ̇) into rd.Y, with the Christoffel-consistent body block
/// F_i = K(u̇_i) + ½[crf(v_i) K(u_i) + crf(u_i) K(v_i) − K(v_i × u_i)] (NOTES §3, E7).
const MatrixX& regressor(const Model& model, RegressorData& rd, const VecIn& q, const VecIn& qd,
                         const VecIn& zeta, const VecIn& zetad);

/// Φ1 (M q̇), Φ2 (Cᵀ q̇) and Φ_G (G) into rd.Y1, rd.Y2, rd.YG from one forward and one backward sweep.
void momentumRegressors(const Model& model, RegressorData& rd, const VecIn& q, const VecIn& qd);

/// Φ_G(q) alone into rd.YG.
const MatrixX& gravityRegressor(const Model& model, RegressorData& rd, const VecIn& q);

/// Φ_fric(q̇) = [diag(q̇), diag(s(q̇)), I] into rd.Yfric, s = the model's Coulomb shape (sign or tanh).
const MatrixX& frictionRegressor(const Model& model, RegressorData& rd, const VecIn& qd);

/// zᵀ K(x) (a 1 × 10 row): the parameter coefficients of the scalar zᵀ I(W) x.
inline Eigen::Matrix<double, 1, 10> inertiaRegressorRow(const Vec6& z, const Vec6& x) {
  const Vec3 z1 = z.head<3>(), z2 = z.tail<3>(), w = x.head<3>(), nu = x.tail<3>();
  const Vec3 hc = nu.cross(z1) + z2.cross(w);
  Eigen::Matrix<double, 1, 10> r;
  r << z2.dot(nu), hc.x(), hc.y(), hc.z(), z1.x() * w.x(), z1.y() * w.y(), z1.z() * w.z(),
      z1.x() * w.y() + z1.y() * w.x(), z1.x() * w.z() + z1.z() * w.x(), z1.y() * w.z() + z1.z() * w.y();
  return r;
}

}  // namespace rclrc
