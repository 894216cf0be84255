// Base parameters by the recursive parameter nullspace algorithm (RPNA; Wensing, Niemeyer, Slotine,
// arXiv:1711.03896; NOTES §4) and by Gautier's numerical QR method.
#include "rclrc/regressors/base_parameters.hpp"

#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>

#include "rclrc/regressors/regressors.hpp"

namespace rclrc {
namespace {

using Mat10 = Eigen::Matrix<double, 10, 10>;

/// The 10-vector of an inertia-shaped 6×6 matrix [J, h^; -h^, m I].
Vec10 fromSpatial(const Mat6& M) {
  Vec10 W;
  W << M(3, 3), M(2, 4), M(0, 5), M(1, 3), M(0, 0), M(1, 1), M(2, 2), M(0, 1), M(0, 2), M(1, 2);
  return W;
}

/// Rate map A_s: I(A_s π) = crf(s) I(π) − I(π) crm(s) (derivative of the inertia under joint motion).
Mat10 rateMap(const Vec6& s) {
  Mat10 A;
  for (int l = 0; l < 10; ++l) {
    const Mat6 I = spatialInertia(Vec10::Unit(l));
    A.col(l) = fromSpatial(crf(s) * I - I * crm(s));
  }
  return A;
}

/// Transfer map A_X: I(A_X π) = Xᵀ I(π) X (the body's inertia seen from the parent frame).
Mat10 transferMap(const Transform& X) {
  Mat10 A;
  for (int l = 0; l < 10; ++l) A.col(l) = inertiaToParent(X, Vec10::Unit(l));
  return A;
}

/// Orthonormal basis of the column space (relative tolerance tol).
MatrixX rangeBasis(const MatrixX& A, double tol) {
  if (A.cols() == 0 || A.rows() == 0) return MatrixX(A.rows(), 0);
  Eigen::JacobiSVD<MatrixX> svd(A, Eigen::ComputeThinU);
  const auto& sv = svd.singularValues();
  const double cut = tol * std::max(1.0, sv.size() ? sv[0] : 0.0);
  int r = 0;
  while (r < sv.size() && sv[r] > cut) ++r;
  return svd.matrixU().leftCols(r);
}

/// Orthonormal basis of the row space, as rows.
MatrixX rowBasis(const MatrixX& A, double tol) { return rangeBasis(A.transpose(), tol).transpose(); }

/// Orthonormal basis of the nullspace of A (columns), A having `cols` columns.
MatrixX nullBasis(const MatrixX& A, int cols, double tol) {
  if (A.rows() == 0) return MatrixX::Identity(cols, cols);
  Eigen::JacobiSVD<MatrixX> svd(A, Eigen::ComputeFullV);
  const auto& sv = svd.singularValues();
  const double cut = tol * std::max(1.0, sv.size() ? sv[0] : 0.0);
  int r = 0;
  while (r < sv.size() && sv[r] > cut) ++r;
  return svd.matrixV().rightCols(cols - r);
}

void finish(BaseParameters& bp, int n10, const MatrixX& Z, int dof) {
  std::sort(bp.selected.begin(), bp.selected.end());
  bp.m = static_cast<int>(bp.selected.size());
  bp.P_m = MatrixX::Zero(n10, bp.m);
  for (int k = 0; k < bp.m; ++k) bp.P_m(bp.selected[k], k) = 1.0;
  bp.Z = Z;
  MatrixX B(n10, n10);
  B << bp.P_m, Z;
  Eigen::FullPivLU<MatrixX> lu(B);
  if (!lu.isInvertible()) throw std::runtime_error("base parameters: [P_m Z] is singular");
  bp.P_p = lu.inverse().topRows(bp.m);
  // Clean round-off: exact zeros and ones of the regrouping stay exact.
  for (int i = 0; i < bp.P_p.rows(); ++i)
    for (int j = 0; j < bp.P_p.cols(); ++j)
      if (std::abs(bp.P_p(i, j)) < 1e-13) bp.P_p(i, j) = 0.0;
  bp.names.clear();
  for (int k = 0; k < bp.m; ++k) {
    std::ostringstream s;
    s << standardParameterName(bp.selected[k], dof);
    for (int j = 0; j < n10; ++j) {
      const double c = bp.P_p(k, j);
      if (j == bp.selected[k] || std::abs(c) < 1e-10) continue;
      s << (c < 0 ? " - " : " + ");
      if (std::abs(std::abs(c) - 1.0) > 1e-10) s << std::abs(c) << " ";
      s << standardParameterName(j, dof);
    }
    bp.names.push_back(s.str());
  }
}

MatrixX stackedRegressor(const Model& model, int samples, unsigned seed);

/// Armature columns after RPNA's link result: column 10n + j (ζ̇_j in row j) is kept when the stacked regressor
/// of the base columns kept so far does not reproduce it (relative residual > tol); otherwise it regroups, and
/// Z gains e_{10n+j} − P_m y with y its least-squares combination (e.g. I_a,1 with link 1's inertia about the
/// fixed first axis).
void addArmature(const Model& model, BaseParameters& bp, MatrixX& Z, double tol) {
  const int n = model.dof(), L = 10 * n, P = model.numInertialParameters();
  if (P == L) return;
  const MatrixX A = stackedRegressor(model, 0, 1);
  MatrixX Zx = MatrixX::Zero(P, Z.cols());
  Zx.topRows(L) = Z;
  for (int j = 0; j < n; ++j) {
    std::vector<int> kept = bp.selected;
    MatrixX B(A.rows(), static_cast<int>(kept.size()));
    for (std::size_t c = 0; c < kept.size(); ++c) B.col(static_cast<int>(c)) = A.col(kept[c]);
    const VectorX a = A.col(L + j);
    const VectorX y = B.colPivHouseholderQr().solve(a);
    if ((B * y - a).norm() > tol * a.norm()) {
      bp.selected.push_back(L + j);
      continue;
    }
    VectorX z = VectorX::Zero(P);
    z[L + j] = 1.0;
    for (std::size_t c = 0; c < kept.size(); ++c) z[kept[c]] -= y[static_cast<int>(c)];
    Zx.conservativeResize(P, Zx.cols() + 1);
    Zx.rightCols(1) = z;
  }
  Z = Zx;
}

BaseParameters rpna(const Model& model, double tol) {
  const int n = model.dof();
  BaseParameters bp;
  bp.method = BaseParameterMethod::Rpna;
  std::vector<MatrixX> V(n), C(n);
  std::vector<MatrixX> nulls(n);
  Vec6 ag = Vec6::Zero();
  ag.tail<3>() = -model.gravity;
  for (int i = 0; i < n; ++i) {
    const Joint& joint = model.joints[i];
    const Vec6 s = joint.motionAxis();
    const bool base_parent = i == 0;
    const MatrixX Vp = base_parent ? MatrixX(ag) : V[i - 1];
    const MatrixX Cp = base_parent ? MatrixX(0, 10) : C[i - 1];
    const Mat10 As = rateMap(s);
    const Mat10 AX = transferMap(joint.X_tree);
    // Attainable velocity span: the parent's span across the tree transform, closed under the joint motion
    // (Krylov with crm(s)), plus the joint axis.
    const MatrixX VJ = joint.X_tree.matrix() * Vp;
    MatrixX K(6, 7 * VJ.cols() + 1);
    MatrixX P = VJ;
    for (int k = 0; k < 7; ++k) {
      K.middleCols(k * VJ.cols(), VJ.cols()) = P;
      P = crm(s) * P;
    }
    K.rightCols(1) = s;
    V[i] = rangeBasis(K, tol);
    // What the ancestors observe of this body (transferred parent outputs), closed under the joint motion.
    const MatrixX Ct = Cp * AX;
    MatrixX O(Ct.rows() * 10, 10);
    MatrixX R = Ct;
    for (int k = 0; k < 10; ++k) {
      O.middleRows(k * Ct.rows(), Ct.rows()) = R;
      R = R * As;
    }
    O = rowBasis(O, tol);
    // Nullspace descriptor N_i: the joint's own outputs sᵀ I(π) v (v in the velocity span) and the rates of
    // the ancestors' outputs. null(N_i) = inertia transfers across joint i that no torque detects.
    MatrixX N(V[i].cols() + O.rows(), 10);
    for (int c = 0; c < V[i].cols(); ++c) N.row(c) = inertiaRegressorRow(s, V[i].col(c));
    N.bottomRows(O.rows()) = O * As;
    N = rowBasis(N, tol);
    MatrixX Cn(Ct.rows() + N.rows(), 10);
    Cn << Ct, N;
    C[i] = rowBasis(Cn, tol);
    // Representative base parameters of body i: unit vectors complementary to null(N_i) (pivoted QR).
    // Greedy in a fixed priority order, so that revolute chains keep Khalil's classical set
    // {Jzz, Jxy, Jxz, Jyz, Jxx, mcx, mcy} and regroup m, mcz and Jyy.
    const int r = static_cast<int>(N.rows());
    static constexpr int kPriority[10] = {kJzz, kJxy, kJxz, kJyz, kJxx, kMCx, kMCy, kJyy, kMCz, kM};
    std::vector<int> chosen;
    for (int l : kPriority) {
      if (static_cast<int>(chosen.size()) == r) break;
      MatrixX sub(N.rows(), static_cast<int>(chosen.size()) + 1);
      for (std::size_t c = 0; c < chosen.size(); ++c) sub.col(static_cast<int>(c)) = N.col(chosen[c]);
      sub.rightCols(1) = N.col(l);
      if (rangeBasis(sub, tol).cols() == sub.cols()) chosen.push_back(l);
    }
    if (static_cast<int>(chosen.size()) != r) throw std::runtime_error("RPNA: no unit-vector complement found");
    for (int l : chosen) bp.selected.push_back(10 * i + l);
    nulls[i] = nullBasis(N, 10, tol);
  }
  // Nullspace basis Z: body rows null(N_i), parent rows −A_{Xtree_i} null(N_i).
  int cols = 0;
  for (const auto& z : nulls) cols += static_cast<int>(z.cols());
  MatrixX Z = MatrixX::Zero(10 * n, cols);
  int c = 0;
  for (int i = 0; i < n; ++i) {
    const int k = static_cast<int>(nulls[i].cols());
    Z.block(10 * i, c, 10, k) = nulls[i];
    if (i > 0) Z.block(10 * (i - 1), c, 10, k) = -transferMap(model.joints[i].X_tree) * nulls[i];
    c += k;
  }
  addArmature(model, bp, Z, tol);
  finish(bp, model.numInertialParameters(), Z, n);
  return bp;
}

/// Φ stacked over random states, q ∈ [-3, 3], q̇ ∈ [-2, 2], q̈ ∈ [-5, 5] (samples·n × 10n).
MatrixX stackedRegressor(const Model& model, int samples, unsigned seed) {
  const int n = model.dof();
  if (samples <= 0) samples = std::max(60, 10 * n);
  RegressorData rd(model);
  MatrixX A(samples * n, model.numInertialParameters());
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  VectorX q(n), qd(n), qdd(n);
  for (int k = 0; k < samples; ++k) {
    for (int j = 0; j < n; ++j) {
      q[j] = 3.0 * U(rng);
      qd[j] = 2.0 * U(rng);
      qdd[j] = 5.0 * U(rng);
    }
    A.middleRows(k * n, n) = regressor(model, rd, q, qd, qd, qdd);
  }
  return A;
}

BaseParameters gautierQr(const Model& model, int samples, unsigned seed, double tol) {
  const int n = model.dof(), P = model.numInertialParameters();
  Eigen::ColPivHouseholderQR<MatrixX> qr(stackedRegressor(model, samples, seed));
  qr.setThreshold(tol);
  const int r = static_cast<int>(qr.rank());
  const MatrixX R = qr.matrixR().topRows(r).template triangularView<Eigen::Upper>();
  const MatrixX R11 = R.leftCols(r), R12 = R.rightCols(P - r);
  const MatrixX B = R11.triangularView<Eigen::Upper>().solve(R12);  // W_base = W_1 + B W_2
  BaseParameters bp;
  bp.method = BaseParameterMethod::Qr;
  const auto& perm = qr.colsPermutation().indices();
  for (int k = 0; k < r; ++k) bp.selected.push_back(perm[k]);
  MatrixX Z = MatrixX::Zero(P, P - r);
  for (int k = 0; k < P - r; ++k) {
    for (int j = 0; j < r; ++j) Z(perm[j], k) = -B(j, k);
    Z(perm[r + k], k) = 1.0;
  }
  finish(bp, P, Z, n);
  return bp;
}

}  // namespace

std::string standardParameterName(int column, int dof) {
  // m3, mcx3, ..., J3xx, ..., J3yz: link number after the mass moments, between J and the axes for inertias;
  // Ia3: armature of joint 3 (columns from 10n on).
  if (dof > 0 && column >= 10 * dof) return "Ia" + std::to_string(column - 10 * dof + 1);
  static const char* kMass[4] = {"m", "mcx", "mcy", "mcz"};
  static const char* kAxes[6] = {"xx", "yy", "zz", "xy", "xz", "yz"};
  const int link = column / 10 + 1, l = column % 10;
  std::ostringstream s;
  if (l < kJxx) s << kMass[l] << link;
  else s << 'J' << link << kAxes[l - kJxx];
  return s.str();
}

BaseParameters computeBaseParameters(const Model& model, BaseParameterMethod method, int samples, unsigned seed,
                                     double tol) {
  if (model.dof() == 0) throw std::invalid_argument("computeBaseParameters: model has no joints");
  try {
    return method == BaseParameterMethod::Rpna ? rpna(model, tol) : gautierQr(model, samples, seed, tol);
  } catch (const std::runtime_error& e) {  // name the model: these surface long after it was loaded
    throw std::runtime_error("model '" + model.name + "': " + e.what() +
                             " (degenerate joint axes or link parameters; check the model file)");
  }
}

VectorX stackedRegressorSingularValues(const Model& model, int samples, unsigned seed) {
  return Eigen::JacobiSVD<MatrixX>(stackedRegressor(model, samples, seed)).singularValues();
}

void selectColumns(const BaseParameters& bp, const MatrixX& Y, MatrixX& out) {
  for (int k = 0; k < bp.m; ++k) out.col(k) = Y.col(bp.selected[k]);
}

BaseMomentumRegressors::BaseMomentumRegressors(int n, int m)
    : P1(MatrixX::Zero(n, m)), P2(MatrixX::Zero(n, m)), PG(MatrixX::Zero(n, m)), Pfr(MatrixX::Zero(n, 3 * n)) {}

// controlRegressor and baseMomentumRegressors: regressors.cpp, beside the one-pass function whose body they share.

}  // namespace rclrc
