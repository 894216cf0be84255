#pragma once
// Base (identifiable) link parameters: W_base = P_p W_link, Φ_base = Φ P_m (docs/notation.md, NOTES §4).
#include <string>
#include <vector>

#include "rclrc/model/model.hpp"

namespace rclrc {

enum class BaseParameterMethod {
  Rpna,  ///< recursive parameter nullspace algorithm (Wensing, Niemeyer, Slotine 2017), on the kinematic tree
  Qr,    ///< Gautier's numerical method: column-pivoted QR of a regressor stacked over random samples
};

struct BaseParameters {
  int m = 0;                     ///< number of base parameters
  std::vector<int> selected;     ///< the m standard-parameter columns kept (P_m = I(:, selected)), ascending
  MatrixX P_m;                   ///< P × m selection (P = 10n, + n with armature: numInertialParameters)
  MatrixX P_p;                   ///< m × P, P_p P_m = I, P_p Z = 0
  MatrixX Z;                     ///< P × (P − m) nullspace basis (regressors annihilate it)
  std::vector<std::string> names;  ///< e.g. "J2xx - J2yy + J3yy + 0.0999 m3 + ..." (m strings)
  BaseParameterMethod method = BaseParameterMethod::Rpna;

  /// W_base = P_p W (W = Model::inertialParameters()).
  VectorX project(const VectorX& W_link) const { return P_p * W_link; }
};

/// Name of standard parameter column c (0-based) of the n × 10n layout, e.g. "m3", "mcx3", "J3xy"; with the
/// model's dof, the armature columns 10n + j are "Ia<j+1>".
std::string standardParameterName(int column, int dof = 0);

/// Relative rank tolerance of the base-parameter decisions (RPNA's subspace SVDs: singular values ≤ tol ·
/// max(1, σ_max) are zero; QR: pivots ≤ tol · |R_00|). Large enough to regroup near-dependences left by
/// rounded geometry (the Gen3's rolls 1.5708 and 3.1416, 3.7e-6 and 7.3e-6 rad off π/2 and π, leave stacked
/// regressor singular values of 2e-6 σ_max), small against the genuine ones (≥ 1e-2 σ_max on the built-in
/// arms). `rclrc info` prints the singular values around the cut. Regrouped near-dependences hold Φ P_m P_p = Φ
/// only to about their size (1e-5 relative on the Gen3).
inline constexpr double kBaseParameterTolerance = 1e-4;

/// Base parameters of a model. Throws std::invalid_argument for unsupported input.
/// `samples` and `seed` are used by the QR method only; `tol` is the rank tolerance (relative).
BaseParameters computeBaseParameters(const Model& model, BaseParameterMethod method = BaseParameterMethod::Rpna,
                                     int samples = 0, unsigned seed = 1, double tol = kBaseParameterTolerance);

/// Singular values (descending) of the link regressor Φ(q, q̇, q̇, q̈) stacked over `samples` random states
/// (0: max(60, 10n)), the matrix of Gautier's QR method: its numerical rank with kBaseParameterTolerance is m.
VectorX stackedRegressorSingularValues(const Model& model, int samples = 0, unsigned seed = 1);

/// Apply P_m without a matrix product: out(:, 0..m-1) = Y(:, selected) (out has ≥ m columns).
void selectColumns(const BaseParameters& bp, const MatrixX& Y, MatrixX& out);

struct RegressorData;

/// The controllers' regressor [Φ(q, q̇, ζ, ζ̇) P_m, Φ_fric(q̇)] into out (n × N, N = m + 3n), the columns in the
/// order of the estimate [W_base; f_v; f_c; f_o]: only the m selected columns computed (bit for bit those of
/// regressor() then selectColumns(), and frictionRegressor()). Uses rd; no allocation.
void controlRegressor(const Model& model, RegressorData& rd, const BaseParameters& bp, const VecIn& q,
                      const VecIn& qd, const VecIn& zeta, const VecIn& zetad, MatrixX& out);
/// controlRegressor() of the q whose joint transforms rd.X_up already holds (computeJointTransforms(model, q,
/// rd.X_up), e.g. copied from another pass over the same q: one set of transforms per step, issue #12). Bit for
/// bit controlRegressor() of that q. Uses rd; no allocation.
void controlRegressorGivenTransforms(const Model& model, RegressorData& rd, const BaseParameters& bp,
                                     const VecIn& qd, const VecIn& zeta, const VecIn& zetad, MatrixX& out);

/// Φ1 P_m, Φ2 P_m, Φ_G P_m (n × m) and Φ_fric (n × 3n) of one (q, q̇): the inputs of the acceleration-free filter.
struct BaseMomentumRegressors {
  BaseMomentumRegressors(int n, int m);
  MatrixX P1, P2, PG, Pfr;
  void swap(BaseMomentumRegressors& o) noexcept {  // buffer swaps, no allocation
    P1.swap(o.P1);
    P2.swap(o.P2);
    PG.swap(o.PG);
    Pfr.swap(o.Pfr);
  }
};

/// momentumRegressors() projected to base parameters, and the friction regressor, into out: only the m selected
/// columns computed (bit for bit those of momentumRegressors() then selectColumns()). Uses rd; no allocation.
void baseMomentumRegressors(const Model& model, RegressorData& rd, const BaseParameters& bp, const VecIn& q,
                            const VecIn& qd, BaseMomentumRegressors& out);

/// controlRegressor() and baseMomentumRegressors() of the same (q, q̇) in one pass (issue #12): one set of joint
/// transforms, one velocity sweep, one carry of the joint axes, and only the m selected columns written. Bit for
/// bit the results of the two separate calls. Uses rd; no allocation.
void controlAndMomentumRegressors(const Model& model, RegressorData& rd, const BaseParameters& bp, const VecIn& q,
                                  const VecIn& qd, const VecIn& zeta, const VecIn& zetad, MatrixX& Y,
                                  BaseMomentumRegressors& mom);

/// The control law's two products with Y = [Φ(q, q̇, ζ, ζ̇) P_m, Φ_fric(q̇)], without forming Y (issue #12), in
/// O(n) instead of O(n²): tau += Y W (a Slotine–Li Newton–Euler pass, NOTES §3 E7, over the parameters π = P_m W
/// scattered to their standard columns) and g = Yᵀ y (N), from Σ_k y_k Φ[k, (i, ·)] = Row(z_i, u̇ − ½ v × u) −
/// ½[Row(v × z_i, u) + Row(u × z_i, v)] with z_i = Σ_{k≤i} y_k X_{k→i} s_k carried up the chain like a velocity.
/// Equal to controlRegressor()'s Y W and Yᵀ y up to rounding (a different order of the same sums). With AVX2
/// (cpu::avx2()) the pass runs in AVX2 + FMA registers, else as controlProductsGeneric: the two agree to rounding,
/// not bit for bit. Uses rd; no allocation.
void controlProducts(const Model& model, RegressorData& rd, const BaseParameters& bp, const VecIn& q,
                     const VecIn& qd, const VecIn& zeta, const VecIn& zetad, const VecIn& W, const VecIn& y,
                     VectorX& tau, VectorX& g);
/// controlProducts' portable pass (Eigen), whatever the CPU.
void controlProductsGeneric(const Model& model, RegressorData& rd, const BaseParameters& bp, const VecIn& q,
                            const VecIn& qd, const VecIn& zeta, const VecIn& zetad, const VecIn& W, const VecIn& y,
                            VectorX& tau, VectorX& g);

/// controlProducts() and baseMomentumRegressors() of the same (q, q̇) in one pass: one set of joint transforms and
/// one forward sweep. mom is bit for bit baseMomentumRegressors()'s, tau and g controlProducts()'. Uses rd; no
/// allocation.
void controlProductsAndMomentumRegressors(const Model& model, RegressorData& rd, const BaseParameters& bp,
                                          const VecIn& q, const VecIn& qd, const VecIn& zeta, const VecIn& zetad,
                                          const VecIn& W, const VecIn& y, VectorX& tau, VectorX& g,
                                          BaseMomentumRegressors& mom);

}  // namespace rclrc
