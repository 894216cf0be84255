#pragma once
// Internal (not installed): the learning step's one-pass regressors into outputs whose structural zeros are
// already in place, so that they are not written again every period (issue #12: about 3 % of RCLRC's step).
//
// Precondition on each output (Y; mom's P1, P2, P_G, Pfr): every entry in the rows k > i of a selected column of
// body i holds +0, and in the friction columns every entry off their diagonals (j, b n + j). It holds for a matrix zero-initialized at its size and since written only by these functions or by
// the public ones of base_parameters.hpp (which write those zeros), or changed by subtracting a matrix of the
// same structure (the q̇-noise mean of Φ2, whose entries there are +0: x − (+0) = x). The filters' own buffers
// are such matrices. Then each result is bit for bit the public function's (tests/test_regressors.cpp); an
// entry the precondition is broken at is left as it was.
#include "rclrc/regressors/base_parameters.hpp"

namespace rclrc::zeros_kept {

/// baseMomentumRegressors() under the precondition above.
void baseMomentumRegressors(const Model& model, RegressorData& rd, const BaseParameters& bp, const VecIn& q,
                            const VecIn& qd, BaseMomentumRegressors& out);
/// controlRegressor() under the precondition above.
void controlRegressor(const Model& model, RegressorData& rd, const BaseParameters& bp, const VecIn& q,
                      const VecIn& qd, const VecIn& zeta, const VecIn& zetad, MatrixX& out);
/// controlRegressorGivenTransforms() under the precondition above.
void controlRegressorGivenTransforms(const Model& model, RegressorData& rd, const BaseParameters& bp,
                                     const VecIn& qd, const VecIn& zeta, const VecIn& zetad, MatrixX& out);
/// controlProductsAndMomentumRegressors() under the precondition above (on mom).
void controlProductsAndMomentumRegressors(const Model& model, RegressorData& rd, const BaseParameters& bp,
                                          const VecIn& q, const VecIn& qd, const VecIn& zeta, const VecIn& zetad,
                                          const VecIn& W, const VecIn& y, VectorX& tau, VectorX& g,
                                          BaseMomentumRegressors& mom);

}  // namespace rclrc::zeros_kept
