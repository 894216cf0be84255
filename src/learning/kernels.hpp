#pragma once
// Hot kernels of the learning step with a runtime-dispatched AVX2 + FMA variant (issue #12). The default build
// targets any x86-64 (SSE2), where Eigen's kernels are 2 doubles wide; the AVX2 variants live in a translation
// unit of their own, compiled with -mavx2 -mfma and free of Eigen, so that no Eigen template is instantiated
// with two different vector ABIs (Debian's KDL and PyKDL are SSE2 builds). Internal header (not installed).
#include "../spatial/cpu.hpp"

namespace rclrc::kernels {

/// The CPU checks of spatial/cpu.hpp, which every layer's kernels share: true when the AVX2 + FMA kernels are
/// compiled in, the CPU has them and RCLRC_SIMD is not "generic" (read once, at library load); avx512() when, in
/// addition, the AVX-512F kernels (the rank update and the unfused kernels below) are compiled in, the CPU has
/// AVX-512F and RCLRC_SIMD is not "avx2". The AVX-512 variants give the same bits as the AVX2 rank update and as
/// the AVX2 and generic variants of the others. variant() names the choice (rclrc_bench's context).
inline bool avx2() noexcept { return cpu::avx2(); }
inline bool avx512() noexcept { return cpu::avx512(); }
inline const char* variant() noexcept { return cpu::variant(); }

/// Largest n·N the AVX2 rank update transposes on the stack (16 KiB; the AVX-512 one keeps Φᵀ and αΦᵀ with rows
/// padded to 8, 2 × 18 KiB), and its largest n; larger problems take the generic path.
constexpr int kSyrkMaxScratch = 2048;
constexpr int kMaxRows = 32;

/// True when syrkLowerAvx2 may be called for n rows of N columns: avx2(), n·N ≤ kSyrkMaxScratch, n ≤ kMaxRows.
inline bool syrkLowerApplies(int n, int N) noexcept {
  return avx2() && n * N <= kSyrkMaxScratch && n <= kMaxRows;
}

/// C(i, j) += alpha Σ_r Φ(r, i) Φ(r, j) for i ≥ j: the lower triangle of C += alpha ΦᵀΦ. C is N × N column-major
/// with leading dimension ldc; Φ is n × N column-major with leading dimension ldp; n·N ≤ kSyrkMaxScratch, n ≤ kMaxRows. Each
/// element is a fused multiply-add chain over r = 0…n−1 in that order. Only call when avx2() is true.
void syrkLowerAvx2(int N, int n, double alpha, const double* Phi, int ldp, double* C, int ldc) noexcept;
/// syrkLowerAvx2 with 8-double vectors and write masks, the columns in groups of 2, 4 or 8 so that 8 to 16
/// element chains run at once: the same contract and the same bits. Only call when avx512() is true.
/// With tau and c given, also c(i) += alpha (Φᵀτ)(i), i < N, in the order and rounding of Eigen's row-major
/// mat-vec `c.noalias() += alpha * (Φ.transpose() * τ)` in the SSE2 build (two partial sums over the rows r in
/// pairs, even and odd, added, then the last row of an odd n, then scaled and added; unfused): bit for bit that
/// expression (rank_update.hpp's rankUpdateLowerAndProduct), from the same transposed Φ.
/// With row_scale (n) given, Φ(r, ·) and τ(r) are taken as row_scale[r] Φ(r, ·) and row_scale[r] τ(r), each
/// product rounded once, as a scaled copy D Φ, D τ would hold them: the bits of that copy, without it.
void syrkLowerAvx512(int N, int n, double alpha, const double* Phi, int ldp, double* C, int ldc,
                     const double* tau = nullptr, double* c = nullptr,
                     const double* row_scale = nullptr) noexcept;

/// b ← (L Lᵀ)⁻¹ b for a lower-triangular L (N × N column-major, leading dimension ldl, nonzero diagonal; the
/// strict upper triangle is not read) and inv_diag[j] = 1 / L(j, j) (kept by the factor: 2N divisions fewer per
/// solve), in blocks of 4 columns: each block's 4 × 4 triangle by the reciprocal diagonal, then the forward solve's rank-4 update below it and the backward solve's four dot products (four
/// partial sums each, added in a fixed order). Deterministic. Only call when avx2() is true.
void cholSolveAvx2(int N, const double* L, int ldl, const double* inv_diag, double* b) noexcept;


/// Largest N for which StagedCholesky forms the inverse factor (lowerInverseSolveAvx2 keeps N doubles on the stack).
constexpr int kMaxInverseN = 512;
/// Columns c0 … c1 − 1 of Z = L⁻¹ for a lower-triangular L (as in cholSolveAvx2: N × N column-major, leading
/// dimension ldl, inv_diag[j] = 1 / L(j, j)), written whole: 0 above the diagonal. Z is N × N column-major with
/// leading dimension ldz. Deterministic. Only call when avx2() is true.
void lowerInverseColumnsAvx2(int N, const double* L, int ldl, const double* inv_diag, int c0, int c1, double* Z,
                             int ldz) noexcept;
/// b ← Zᵀ(Z b) = (L Lᵀ)⁻¹ b with Z = L⁻¹ from lowerInverseColumnsAvx2 (every column, zeros above the diagonal
/// read as such), N ≤ kMaxInverseN. Deterministic. Only call when avx2() is true.
void lowerInverseSolveAvx2(int N, const double* Z, int ldz, double* b) noexcept;

/// Widest panel the two Cholesky panel kernels take.
constexpr int kMaxPanel = 16;

/// The left-looking update of a Cholesky panel (StagedCholesky): L(r, c) −= Σ_{k<j} L(r, k) L(c, k) for rows
/// j ≤ r < N and columns j ≤ c < j + b (the whole N − j by b block, the diagonal block's upper part included, as
/// Eigen's block product does), each element one fused chain over k in order. L is column-major N × N with
/// leading dimension ldl. b ≤ kMaxPanel. Only call when avx2() is true.
void cholPanelUpdateAvx2(int N, int j, int b, double* L, int ldl) noexcept;
/// The rows below a factored diagonal block: X L_Dᵀ = L(j+b:N, j:j+b) in place, L_D = L(j:j+b, j:j+b) lower
/// triangular with a nonzero diagonal. b ≤ kMaxPanel. Only call when avx2() is true.
void cholPanelSolveAvx2(int N, int j, int b, double* L, int ldl) noexcept;


/// The window's block shift, element-wise for k < m: if remove, (s, e) += −slot[k]; then (s, e) += block[k];
/// slot[k] = block[k]; block[k] = 0; se[k] = s[k] + e[k]. (s, e) += x is Knuth's TwoSum with the error into e (Neumaier
/// summation), adds and subtracts only, so both variants give the same bits.
void compensatedShiftGeneric(int m, double* s, double* e, double* se, double* slot, double* block,
                             bool remove) noexcept;
void compensatedShiftAvx2(int m, double* s, double* e, double* se, double* slot, double* block,
                          bool remove) noexcept;
inline void compensatedShift(int m, double* s, double* e, double* se, double* slot, double* block,
                             bool remove) noexcept {
  if (avx2())
    compensatedShiftAvx2(m, s, e, se, slot, block, remove);
  else
    compensatedShiftGeneric(m, s, e, se, slot, block, remove);
}

/// The learning filters' element-wise passes (filtered_regressor.cpp), for k < len:
///   blend:         out[k] = s[k] + g (u[k] − s[k])  (LowPassFilter's zero-order-hold update into another buffer);
///   blendMean:     out[k] = s[k] + g (½(a[k] + b[k]) − s[k]), and copy[k] = out[k] (the friction columns'
///                  trapezoid, whose new state is also the last 3n columns of Φ_f);
///   driveAndBlend: d = (−ad p1[k] − ½(p2[k] + q2[k])) + ½(pg[k] + qg[k]), v = x[k] + g (d − x[k]) (+ c p1[k] if
///                  restate), xn[k] = v, phi[k] = ad q1[k] + v (the acceleration-free filter's n × m part).
/// Multiplies, adds and subtracts in the order written, none fused (kernels.cpp and kernels_avx512.cpp are built
/// with -ffp-contract=off, kernels_avx2_exact.cpp without FMA), so the three variants give the same bits, those
/// of the Eigen expressions they replaced in the portable build. The output arrays must not overlap the inputs.
void blendGeneric(long len, const double* s, const double* u, double g, double* out) noexcept;
void blendAvx2(long len, const double* s, const double* u, double g, double* out) noexcept;
void blendAvx512(long len, const double* s, const double* u, double g, double* out) noexcept;
void blendMeanGeneric(long len, const double* s, const double* a, const double* b, double g, double* out,
                      double* copy) noexcept;
void blendMeanAvx2(long len, const double* s, const double* a, const double* b, double g, double* out,
                   double* copy) noexcept;
void blendMeanAvx512(long len, const double* s, const double* a, const double* b, double g, double* out,
                     double* copy) noexcept;
void driveAndBlendGeneric(long len, double ad, double g, bool restate, double c, const double* p1,
                          const double* p2, const double* q2, const double* pg, const double* qg, const double* q1,
                          const double* x, double* xn, double* phi) noexcept;
void driveAndBlendAvx2(long len, double ad, double g, bool restate, double c, const double* p1, const double* p2,
                       const double* q2, const double* pg, const double* qg, const double* q1, const double* x,
                       double* xn, double* phi) noexcept;
void driveAndBlendAvx512(long len, double ad, double g, bool restate, double c, const double* p1,
                         const double* p2, const double* q2, const double* pg, const double* qg, const double* q1,
                         const double* x, double* xn, double* phi) noexcept;
/// blend and blendMean on the friction columns' only nonzeros: the 3n entries (j, b n + j), b = 0, 1, 2, of an
/// n × 3n column-major block (Φ_fric = [diag(q̇), diag(s(q̇)), I], and every filtered Φ_f's last 3n columns
/// alike); the other entries of out (and copy) are not touched: the filters keep them at +0, which the dense
/// passes would write again (+0 + g (+0 − +0) = +0). Element by element blendGeneric's and blendMeanGeneric's
/// operations (kernels.cpp), so the same bits as the dense passes on those entries.
void blendFrictionDiagonals(int n, const double* s, const double* u, double g, double* out) noexcept;
void blendMeanFrictionDiagonals(int n, const double* s, const double* a, const double* b, double g, double* out,
                                double* copy) noexcept;
inline void blend(long len, const double* s, const double* u, double g, double* out) noexcept {
  if (avx512()) blendAvx512(len, s, u, g, out);
  else if (avx2()) blendAvx2(len, s, u, g, out);
  else blendGeneric(len, s, u, g, out);
}
inline void blendMean(long len, const double* s, const double* a, const double* b, double g, double* out,
                      double* copy) noexcept {
  if (avx512()) blendMeanAvx512(len, s, a, b, g, out, copy);
  else if (avx2()) blendMeanAvx2(len, s, a, b, g, out, copy);
  else blendMeanGeneric(len, s, a, b, g, out, copy);
}
inline void driveAndBlend(long len, double ad, double g, bool restate, double c, const double* p1, const double* p2,
                          const double* q2, const double* pg, const double* qg, const double* q1, const double* x,
                          double* xn, double* phi) noexcept {
  if (avx512()) driveAndBlendAvx512(len, ad, g, restate, c, p1, p2, q2, pg, qg, q1, x, xn, phi);
  else if (avx2()) driveAndBlendAvx2(len, ad, g, restate, c, p1, p2, q2, pg, qg, q1, x, xn, phi);
  else driveAndBlendGeneric(len, ad, g, restate, c, p1, p2, q2, pg, qg, q1, x, xn, phi);
}

/// The number of k < len with !(|x[k]| ≤ bound): entries beyond the bound, ±Inf beyond any finite bound, and
/// every NaN (the comparison fails). With bound = DBL_MAX it counts the non-finite entries. A predicate, no
/// arithmetic: the variants agree exactly. The control step's sample and result checks (448 + 3 × 64 entries
/// a step for the Panda; the generic loop is scalar, GCC does not vectorize a count of double comparisons at SSE2).
long countBeyondGeneric(long len, const double* x, double bound) noexcept;
long countBeyondAvx2(long len, const double* x, double bound) noexcept;
long countBeyondAvx512(long len, const double* x, double bound) noexcept;
inline long countBeyond(long len, const double* x, double bound) noexcept {
  if (avx512()) return countBeyondAvx512(len, x, bound);
  if (avx2()) return countBeyondAvx2(len, x, bound);
  return countBeyondGeneric(len, x, bound);
}

/// y ← y + A x (accumulate) or y ← A x, A rows × cols column-major with leading dimension lda, in the order of
/// Eigen 3.4's column-major matrix-vector kernel: per row i and block of columns (all of them below 128 columns,
/// else blocks of 16), c = +0, c ← c + A(i, j) x_j for j in order (a multiply and an add, unfused), then
/// y_i ← y_i + c. So the variants give the bits of `y.noalias() += A * x` (and of `= A * x`, since +0 + c = c for
/// a c that is never −0) in the portable build. The step's Y Ŵ and the memory's Φ_f x (n × N).
void gemvColMajorGeneric(int rows, int cols, const double* A, int lda, const double* x, double* y,
                         bool accumulate) noexcept;
void gemvColMajorAvx2(int rows, int cols, const double* A, int lda, const double* x, double* y,
                      bool accumulate) noexcept;
void gemvColMajorAvx512(int rows, int cols, const double* A, int lda, const double* x, double* y,
                        bool accumulate) noexcept;
inline void gemvColMajor(int rows, int cols, const double* A, int lda, const double* x, double* y,
                         bool accumulate) noexcept {
  if (avx512()) gemvColMajorAvx512(rows, cols, A, lda, x, y, accumulate);
  else if (avx2()) gemvColMajorAvx2(rows, cols, A, lda, x, y, accumulate);
  else gemvColMajorGeneric(rows, cols, A, lda, x, y, accumulate);
}
/// Eigen's column blocking of that kernel, shared by the variants. (For one row Eigen takes a dot product
/// instead: kernels::gemv in rank_update.hpp leaves that case to Eigen.)
inline int gemvBlockCols(int rows, int cols) noexcept {
  return cols < 128 ? cols : (static_cast<long>(rows) * 8 < 32000 ? 16 : 4);
}

/// y = A x for a symmetric A stored in its lower triangle (N × N column-major, leading dimension lda; the strict
/// upper triangle is not read), in a fixed order of operations. Only call when avx2() is true.
void symvLowerAvx2(int N, const double* A, int lda, const double* x, double* y) noexcept;

}  // namespace rclrc::kernels
