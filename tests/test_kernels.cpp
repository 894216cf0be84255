// The AVX2 + FMA kernels (src/learning/kernels.hpp) against Eigen: the rank update of a lower triangle and the
// Cholesky solve, on random data with fixed seeds, for sizes that exercise every masked head and tail, leading
// dimensions larger than the sizes, and the untouched strict upper triangle. Skipped where the CPU (or the
// build, RCLRC_SIMD_DISPATCH=OFF, or RCLRC_SIMD=generic) has no AVX2 variant.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "../src/learning/kernels.hpp"
#include "../src/learning/rank_update.hpp"
#include "rclrc/spatial/spatial.hpp"

namespace rclrc {
namespace {

MatrixX randomMatrix(int rows, int cols, std::mt19937& rng) {
  std::normal_distribution<double> g;
  MatrixX A(rows, cols);
  for (int j = 0; j < cols; ++j)
    for (int i = 0; i < rows; ++i) A(i, j) = g(rng);
  return A;
}

TEST(Kernels, SyrkLowerMatchesEigen) {
  if (!kernels::avx2()) GTEST_SKIP() << "no AVX2 variant here (" << kernels::variant() << ")";
  std::mt19937 rng(42);
  int cases = 0, wide = 0;
  for (int N : {1, 2, 3, 4, 5, 7, 8, 9, 15, 16, 17, 31, 33, 40, 41, 64, 65, 70, 130, 200})
    for (int n : {1, 2, 6, 7, 12}) {
      if (n * N > kernels::kSyrkMaxScratch) continue;
      const MatrixX Pbig = randomMatrix(n + 3, N, rng);  // Φ = its first n rows: leading dimension n + 3
      const MatrixX P = Pbig.topRows(n);
      MatrixX Cbig = randomMatrix(N + 5, N, rng), ref = Cbig.topRows(N);
      const MatrixX before = Cbig;
      ref.selfadjointView<Eigen::Lower>().rankUpdate(P.transpose(), 0.37);
      kernels::syrkLowerAvx2(N, n, 0.37, Pbig.data(), n + 3, Cbig.data(), N + 5);
      if (kernels::avx512()) {  // the AVX-512 variant: the same bits, inside and outside the lower triangle
        MatrixX C512 = before;
        kernels::syrkLowerAvx512(N, n, 0.37, Pbig.data(), n + 3, C512.data(), N + 5);
        ASSERT_TRUE(C512 == Cbig) << N << "x" << n;
        ++wide;
      }
      for (int j = 0; j < N; ++j)
        for (int i = 0; i < N + 5; ++i) {
          if (i >= N || i < j) {  // outside the lower triangle: untouched, bit for bit
            ASSERT_EQ(Cbig(i, j), before(i, j)) << N << "x" << n << " (" << i << "," << j << ")";
          } else {
            const double scale = std::abs(before(i, j)) + 0.37 * P.col(i).cwiseAbs().dot(P.col(j).cwiseAbs());
            ASSERT_NEAR(Cbig(i, j), ref(i, j), 4e-16 * (n + 2) * scale) << N << "x" << n;
          }
        }
      ++cases;
    }
  EXPECT_GT(cases, 60);
  if (!kernels::avx512()) std::printf("no AVX-512F variant here (%s): only the AVX2 one checked\n", kernels::variant());
  else EXPECT_EQ(wide, cases);
}

// Each element of the rank update is the fused chain c ← fma(αΦ(r, j), Φ(r, i), c) over r = 0…n−1 in that
// order (the kernels' contract, which makes their variants agree and the memory's sums reproducible): compared
// bit for bit with that chain written out, on dense matrices and on ones with zero entries, zero rows of a
// column, zero columns and zero column pairs, at random and in the filtered regressors' pattern (column j nonzero
// in rows 0…b(j) only, or in one row).
TEST(Kernels, SyrkLowerIsTheFusedChainBitForBit) {
  if (!kernels::avx2()) GTEST_SKIP() << "no AVX2 variant here (" << kernels::variant() << ")";
  std::mt19937 rng(2026);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int cases = 0, zeros = 0;
  for (int N : {2, 3, 5, 8, 9, 17, 33, 64, 65, 70})
    for (int n : {1, 2, 7, 12})
      for (int pattern = 0; pattern < 4; ++pattern) {
        if (n * N > kernels::kSyrkMaxScratch) continue;
        MatrixX P = randomMatrix(n + 2, N, rng);  // leading dimension n + 2
        for (int j = 0; j < N; ++j) {
          const int last = static_cast<int>(u(rng) * n), only = static_cast<int>(u(rng) * n);
          for (int r = 0; r < n; ++r) {
            bool zero = false;
            if (pattern == 0) zero = u(rng) < 0.5;                                        // scattered
            else if (pattern == 1) zero = j % 3 == 2 ? r != only : r > last;               // the regressors'
            else if (pattern == 2) zero = (j / 2) % 3 == 1 || (j % 5 == 0 && r % 2 == 0);  // zero pairs, rows
            if (zero) P(r, j) = 0.0, ++zeros;  // pattern 3: none
          }
        }
        const MatrixX before = randomMatrix(N + 3, N, rng);
        MatrixX ref = before;
        const double alpha = 0.37;
        for (int j = 0; j < N; ++j)
          for (int i = j; i < N; ++i) {
            double c = ref(i, j);
            for (int r = 0; r < n; ++r) c = std::fma(alpha * P(r, j), P(r, i), c);
            ref(i, j) = c;
          }
        MatrixX C = before;
        kernels::syrkLowerAvx2(N, n, alpha, P.data(), n + 2, C.data(), N + 3);
        ASSERT_TRUE(C == ref) << "AVX2 " << N << "x" << n << " pattern " << pattern;
        if (kernels::avx512()) {
          MatrixX C512 = before;
          kernels::syrkLowerAvx512(N, n, alpha, P.data(), n + 2, C512.data(), N + 3);
          ASSERT_TRUE(C512 == ref) << "AVX-512 " << N << "x" << n << " pattern " << pattern;
        }
        ++cases;
      }
  EXPECT_GT(cases, 130);
  EXPECT_GT(zeros, 1000);
}

// The AVX-512 rank update's product c += αΦᵀτ (the memory's N sum, from the kernel's own transposed Φ) against
// Eigen's `c.noalias() += α * (Φ.transpose() * τ)` bit for bit, through rankUpdateLowerAndProduct (every path:
// the fused one where it applies, else Eigen's), for row counts of every parity up to 32 and column counts with
// every tail; C as rankUpdateLower leaves it.
TEST(Kernels, RankUpdateAndProductEqualsEigenBitForBit) {
  std::mt19937 rng(909);
  int cases = 0;
  for (int N : {1, 2, 3, 8, 9, 17, 43, 64, 65, 70, 120})
    for (int n = 1; n <= 32; n += (n < 8 ? 1 : 5)) {
      if (n * N > kernels::kSyrkMaxScratch) continue;
      const MatrixX Pbig = randomMatrix(n + 1, N, rng);
      const Eigen::Ref<const MatrixX> P = Pbig.topRows(n);  // leading dimension n + 1, as a block
      const VectorX tau = randomMatrix(n, 1, rng), c0 = randomMatrix(N, 1, rng);
      const MatrixX C0 = randomMatrix(N, N, rng);
      MatrixX C = C0, C_ref = C0;
      VectorX c = c0, c_ref = c0;
      kernels::rankUpdateLowerAndProduct(C, P, 1e-3, tau, c);
      kernels::rankUpdateLower(C_ref, P, 1e-3);
      c_ref.noalias() += 1e-3 * (P.transpose() * tau);
      ASSERT_TRUE(c == c_ref) << N << "x" << n << " (" << kernels::variant() << ")";
      ASSERT_TRUE(C == C_ref) << N << "x" << n;
      ++cases;
    }
  EXPECT_GT(cases, 80);
}

// The row scale of the fused rank update (the memory's weighted push, ReversalWeights): Φ and τ taken as D Φ,
// D τ give the bits of passing that scaled copy, C and c, with weights of every size including 0 and 1.
TEST(Kernels, RowScaledRankUpdateEqualsTheScaledCopy) {
  std::mt19937 rng(913);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int cases = 0;
  for (int N : {2, 3, 8, 9, 17, 64, 70})
    for (int n : {1, 2, 3, 7, 12, 32}) {
      if (!kernels::rankUpdateAndProductFused(n, N)) continue;  // where the fused kernel applies
      const MatrixX Pbig = randomMatrix(n + 1, N, rng);
      const Eigen::Ref<const MatrixX> P = Pbig.topRows(n);
      VectorX s(n);
      for (int r = 0; r < n; ++r) s[r] = r % 5 == 3 ? 0.0 : r % 5 == 4 ? 1.0 : U(rng);
      const VectorX tau = randomMatrix(n, 1, rng), c0 = randomMatrix(N, 1, rng);
      const MatrixX C0 = randomMatrix(N, N, rng);
      const MatrixX Ps = s.asDiagonal() * P;
      const VectorX taus = s.cwiseProduct(tau);
      MatrixX C = C0, C_ref = C0;
      VectorX c = c0, c_ref = c0;
      kernels::rankUpdateLowerAndProduct(C, P, 1e-3, tau, c, s.data());
      kernels::rankUpdateLowerAndProduct(C_ref, Ps, 1e-3, taus, c_ref);
      ASSERT_TRUE(C == C_ref) << N << "x" << n;
      ASSERT_TRUE(c == c_ref) << N << "x" << n;
      ++cases;
    }
  if (cases == 0) GTEST_SKIP() << "the fused rank update does not apply here (" << kernels::variant() << ")";
  EXPECT_GT(cases, 30);
}

TEST(Kernels, CholSolveMatchesEigen) {
  if (!kernels::avx2()) GTEST_SKIP() << "no AVX2 variant here (" << kernels::variant() << ")";
  std::mt19937 rng(7);
  for (int N : {1, 2, 3, 4, 5, 8, 9, 17, 64, 65}) {
    const MatrixX G = randomMatrix(N, N, rng);
    const MatrixX A = G * G.transpose() + N * MatrixX::Identity(N, N);
    MatrixX Lbig = randomMatrix(N + 2, N, rng);  // leading dimension N + 2; garbage above the diagonal
    const MatrixX L = A.llt().matrixL();
    for (int j = 0; j < N; ++j)
      for (int i = j; i < N; ++i) Lbig(i, j) = L(i, j);
    const VectorX b = randomMatrix(N, 1, rng);
    VectorX x = b;
    const VectorX inv = L.diagonal().cwiseInverse();
    kernels::cholSolveAvx2(N, Lbig.data(), N + 2, inv.data(), x.data());
    const VectorX ref = A.llt().solve(b);
    EXPECT_LE((x - ref).norm(), 1e-13 * ref.norm()) << N;
    EXPECT_LE((A * x - b).norm(), 1e-12 * b.norm()) << N;
  }
}

TEST(Kernels, LowerInverseMatchesEigen) {
  // Z = L⁻¹ in column ranges of every alignment (whole, by 8, by 3, one column), written whole with exact zeros
  // above the diagonal, against Eigen's triangular solve; then b ← Zᵀ(Z b) against the Cholesky solve, for sizes
  // with every tail of the 4-wide and 32-row loops and leading dimensions larger than N.
  if (!kernels::avx2()) GTEST_SKIP() << "no AVX2 variant here (" << kernels::variant() << ")";
  std::mt19937 rng(13);
  for (int N : {1, 2, 3, 4, 5, 7, 8, 9, 17, 31, 32, 33, 36, 64, 65, 70, 130}) {
    const MatrixX G = randomMatrix(N, N, rng);
    const MatrixX A = G * G.transpose() + N * MatrixX::Identity(N, N);
    const MatrixX L = A.llt().matrixL();
    const VectorX inv = L.diagonal().cwiseInverse();
    MatrixX Lbig = randomMatrix(N + 2, N, rng);  // garbage above the diagonal and below row N
    for (int j = 0; j < N; ++j)
      for (int i = j; i < N; ++i) Lbig(i, j) = L(i, j);
    const MatrixX Zref = L.triangularView<Eigen::Lower>().solve(MatrixX::Identity(N, N));
    for (int step : {N, 8, 3, 1}) {
      MatrixX Zbig = randomMatrix(N + 1, N, rng);  // leading dimension N + 1, garbage everywhere first
      const MatrixX before = Zbig;
      for (int c0 = 0; c0 < N; c0 += step)
        kernels::lowerInverseColumnsAvx2(N, Lbig.data(), N + 2, inv.data(), c0, std::min(N, c0 + step), Zbig.data(),
                                         N + 1);
      for (int j = 0; j < N; ++j) {
        ASSERT_EQ(Zbig(N, j), before(N, j)) << N;  // the row past N is not written
        for (int i = 0; i < j; ++i) ASSERT_EQ(Zbig(i, j), 0.0) << N << " (" << i << "," << j << ")";
      }
      const MatrixX Z = Zbig.topRows(N);
      EXPECT_LE((Z - Zref).cwiseAbs().maxCoeff(), 1e-14 * Zref.cwiseAbs().maxCoeff()) << N << " by " << step;
      const VectorX b = randomMatrix(N, 1, rng);
      VectorX x = b;
      kernels::lowerInverseSolveAvx2(N, Zbig.data(), N + 1, x.data());
      const VectorX ref = A.llt().solve(b);
      EXPECT_LE((x - ref).norm(), 1e-13 * ref.norm()) << N;
      VectorX x2 = b;  // deterministic
      kernels::lowerInverseSolveAvx2(N, Zbig.data(), N + 1, x2.data());
      EXPECT_TRUE(x2 == x) << N;
    }
  }
}


TEST(Kernels, LowerInverseSolveIsItsChainsBitForBit) {
  // The solve through Z = L⁻¹ as the chains it is defined by, written out: y_i = fma(Z(i, k), b_k, ·) over k = 0…i
  // from +0, then for each column k of Z (in blocks of four from k0 = 4⌊k/4⌋) four lane sums over the rows i ≥ k0
  // in steps of four, added as (a0 + a1) + (a2 + a3), then the last rows' fma. Bit for bit, for sizes with every
  // tail, leading dimension > N; the exact zeros above the diagonal are terms the kernel may skip or not.
  if (!kernels::avx2()) GTEST_SKIP() << "no AVX2 variant here (" << kernels::variant() << ")";
  std::mt19937 rng(29);
  for (int N : {1, 2, 3, 4, 5, 7, 8, 9, 17, 31, 32, 33, 36, 63, 64, 65, 70, 130}) {
    MatrixX Z = randomMatrix(N + 1, N, rng);
    for (int j = 0; j < N; ++j)
      for (int i = 0; i < j; ++i) Z(i, j) = 0.0;  // lower triangular, as lowerInverseColumnsAvx2 writes it
    const VectorX b = randomMatrix(N, 1, rng);
    VectorX y(N), ref(N);
    for (int i = 0; i < N; ++i) {
      double a = 0.0;
      for (int k = 0; k <= i; ++k) a = std::fma(Z(i, k), b[k], a);
      y[i] = a;
    }
    for (int k = 0; k < N; ++k) {
      const int k0 = k / 4 * 4;
      double a[4] = {0.0, 0.0, 0.0, 0.0};
      int i = k0;
      for (; i + 4 <= N; i += 4)
        for (int l = 0; l < 4; ++l) a[l] = std::fma(Z(i + l, k), y[i + l], a[l]);
      double d = (a[0] + a[1]) + (a[2] + a[3]);
      for (; i < N; ++i) d = std::fma(Z(i, k), y[i], d);
      ref[k] = d;
    }
    VectorX x = b;
    kernels::lowerInverseSolveAvx2(N, Z.data(), N + 1, x.data());
    for (int k = 0; k < N; ++k) ASSERT_EQ(x[k], ref[k]) << "N " << N << " row " << k;
  }
}

TEST(Kernels, CholPanelKernelsMatchEigen) {
  // The panel update and the solve below a diagonal block, against Eigen's block product and triangular solve,
  // for panels at every position (first, middle, last and short), widths 1…kMaxPanel, leading dimension > N.
  if (!kernels::avx2()) GTEST_SKIP() << "no AVX2 variant here (" << kernels::variant() << ")";
  std::mt19937 rng(11);
  int cases = 0;
  for (int N : {1, 3, 4, 7, 8, 9, 13, 17, 33, 64, 65, 70})
    for (int b : {1, 2, 3, 4, 5, 8, 16})
      for (int j = 0; j < N; j += std::max(1, N / 3)) {
        const int bb = std::min(b, N - j);
        MatrixX big = randomMatrix(N + 3, N, rng);  // leading dimension N + 3
        MatrixX L = big.topRows(N);
        for (int c = j; c < j + bb; ++c) L(c, c) = big(c, c) = 2.0 + std::abs(L(c, c));  // a usable L_D
        MatrixX ref = L;
        ref.block(j, j, N - j, bb).noalias() -= L.block(j, 0, N - j, j) * L.block(j, 0, bb, j).transpose();
        kernels::cholPanelUpdateAvx2(N, j, bb, big.data(), N + 3);
        const double scale = 1.0 + L.cwiseAbs().maxCoeff() * L.cwiseAbs().maxCoeff() * (j + 1);
        for (int c = 0; c < N; ++c)
          for (int r = 0; r < N + 3; ++r) {
            const bool inside = r >= j && r < N && c >= j && c < j + bb;
            if (!inside) ASSERT_EQ(big(r, c), r < N ? L(r, c) : big(r, c)) << N << " " << j << " " << bb;
            else ASSERT_NEAR(big(r, c), ref(r, c), 1e-15 * scale) << N << " " << j << " " << bb;
          }
        // The solve: rows below the block against its lower triangle.
        const int below = N - j - bb;
        if (below > 0) {
          MatrixX X = big.topRows(N);
          for (int c = j; c < j + bb; ++c) X(c, c) = big(c, c) = 2.0 + std::abs(X(c, c));
          MatrixX refs = X;
          refs.block(j, j, bb, bb).triangularView<Eigen::Lower>().transpose().solveInPlace<Eigen::OnTheRight>(
              refs.block(j + bb, j, below, bb));
          kernels::cholPanelSolveAvx2(N, j, bb, big.data(), N + 3);
          for (int c = 0; c < N; ++c)
            for (int r = 0; r < N; ++r) {
              const bool inside = r >= j + bb && c >= j && c < j + bb;
              if (!inside) ASSERT_EQ(big(r, c), X(r, c));
              else ASSERT_NEAR(big(r, c), refs(r, c), 1e-13 * (1.0 + refs.cwiseAbs().maxCoeff())) << N << " " << j;
            }
        }
        ++cases;
      }
  EXPECT_GT(cases, 150);
}


TEST(Kernels, CompensatedShiftVariantsAgreeBitForBit) {
  // The window's block shift: generic and AVX2 give the same bits, and both equal the two-pass Neumaier sum
  // (−oldest, then +block) they replace; lengths with every tail, with and without a block leaving.
  std::mt19937 rng(5);
  for (int m : {1, 2, 3, 4, 5, 8, 13, 64, 67})
    for (const bool remove : {false, true}) {
      const MatrixX r = randomMatrix(m, 5, rng);
      VectorX s = 1e6 * r.col(0), e = 1e-11 * r.col(1), slot = r.col(2), block = 1e-3 * r.col(3);
      VectorX s1 = s, e1 = e, se1(m), slot1 = slot, s2 = s, e2 = e, se2(m), slot2 = slot, b1 = block, b2 = block;
      kernels::compensatedShiftGeneric(m, s1.data(), e1.data(), se1.data(), slot1.data(), b1.data(), remove);
      EXPECT_TRUE(b1.isZero(0.0)) << m;  // the block is cleared for the next one
      if (kernels::avx2()) {
        kernels::compensatedShiftAvx2(m, s2.data(), e2.data(), se2.data(), slot2.data(), b2.data(), remove);
        EXPECT_TRUE(s1 == s2 && e1 == e2 && se1 == se2 && slot1 == slot2 && b2.isZero(0.0)) << m;
      }
      for (int k = 0; k < m; ++k) {  // the reference: Neumaier's branchy form, one term at a time
        auto add = [](double& sk, double& ek, double x) {
          const double t = sk + x;
          ek += std::abs(sk) >= std::abs(x) ? (sk - t) + x : (x - t) + sk;
          sk = t;
        };
        if (remove) add(s[k], e[k], -slot[k]);
        add(s[k], e[k], block[k]);
      }
      EXPECT_TRUE(s1 == s && e1 == e) << m;
      EXPECT_TRUE(slot1 == block) << m;
      EXPECT_TRUE(se1 == VectorX(s + e)) << m;
    }
}

TEST(Kernels, FilterPassesVariantsAgreeBitForBit) {
  // The learning filters' element-wise passes: generic, AVX2 and AVX-512 give the same bits (all unfused), nothing is
  // written past len, and both equal the Eigen expressions they replaced in filtered_regressor.cpp — bit for bit
  // where this file is compiled without FMA (the portable build), to a rounding where the compiler may fuse.
  std::mt19937 rng(11);
  std::vector<int> lens;
  for (int len = 0; len <= 17; ++len) lens.push_back(len);
  for (int len : {147, 301, 448}) lens.push_back(len);
  constexpr double kSentinel = 12345.0;
  int variants = 0;
  auto sameOrClose = [](const VectorX& a, const VectorX& b, double scale) {
#if defined(__FMA__)
    return a.size() == b.size() && (a.size() == 0 || (a - b).cwiseAbs().maxCoeff() <= 4e-16 * scale);
#else
    (void)scale;
    return a == b;
#endif
  };
  for (int len : lens)
    for (const bool restate : {false, true}) {
      const MatrixX r = randomMatrix(len + 8, 9, rng);  // 8 more rows: the sentinels' room
      auto col = [&](int j) { return VectorX(r.col(j)); };
      const VectorX p1 = col(0), p2 = col(1), q2 = col(2), pg = col(3), qg = col(4), q1 = col(5), x = col(6);
      const double ad = 4.98752, g = 0.00995, c = restate ? -0.0123 : 0.0;
      // blend, blendMean and driveAndBlend: generic, AVX2 and AVX-512 (those the CPU has), into buffers with
      // sentinels past len.
      std::vector<VectorX> out(3 * 5, VectorX::Constant(len + 8, kSentinel));
      for (int v = 0; v < 3; ++v) {
        if ((v == 1 && !kernels::avx2()) || (v == 2 && !kernels::avx512())) continue;
        VectorX* o = &out[5 * v];
        if (v == 0) {
          kernels::blendGeneric(len, x.data(), p1.data(), g, o[0].data());
          kernels::blendMeanGeneric(len, x.data(), p2.data(), q2.data(), g, o[1].data(), o[2].data());
          kernels::driveAndBlendGeneric(len, ad, g, restate, c, p1.data(), p2.data(), q2.data(), pg.data(),
                                        qg.data(), q1.data(), x.data(), o[3].data(), o[4].data());
        } else if (v == 1) {
          kernels::blendAvx2(len, x.data(), p1.data(), g, o[0].data());
          kernels::blendMeanAvx2(len, x.data(), p2.data(), q2.data(), g, o[1].data(), o[2].data());
          kernels::driveAndBlendAvx2(len, ad, g, restate, c, p1.data(), p2.data(), q2.data(), pg.data(),
                                     qg.data(), q1.data(), x.data(), o[3].data(), o[4].data());
        } else {
          kernels::blendAvx512(len, x.data(), p1.data(), g, o[0].data());
          kernels::blendMeanAvx512(len, x.data(), p2.data(), q2.data(), g, o[1].data(), o[2].data());
          kernels::driveAndBlendAvx512(len, ad, g, restate, c, p1.data(), p2.data(), q2.data(), pg.data(),
                                       qg.data(), q1.data(), x.data(), o[3].data(), o[4].data());
        }
        for (int i = 0; i < 5; ++i)
          for (int k = len; k < len + 8; ++k) ASSERT_EQ(o[i][k], kSentinel) << len << " output " << i;
        if (v > 0) {
          for (int i = 0; i < 5; ++i) ASSERT_TRUE(o[i] == out[i]) << "variant " << v << ", " << len << " output " << i;
        }
        ++variants;
      }
      // The Eigen expressions of filtered_regressor.cpp before these kernels.
      const auto h = Eigen::seqN(0, len);
      const VectorX b0 = x(h) + g * (p1(h) - x(h));
      const VectorX b1 = x(h) + g * (0.5 * (p2(h) + q2(h)) - x(h));
      const VectorX d = (-ad * p1(h) - 0.5 * (p2(h) + q2(h))) + 0.5 * (pg(h) + qg(h));
      VectorX v = x(h) + g * (d - x(h));
      if (restate) v += c * p1(h);
      const VectorX phi = ad * q1(h) + v;
      const double scale = 10.0;  // every input is N(0, 1) and len + 8 ≤ 456 rows: |terms| ≤ 10 · ad
      EXPECT_TRUE(sameOrClose(out[0].head(len), b0, scale)) << len;
      EXPECT_TRUE(sameOrClose(out[1].head(len), b1, scale) && out[2] == out[1]) << len;
      EXPECT_TRUE(sameOrClose(out[3].head(len), v, scale * ad)) << len;
      EXPECT_TRUE(sameOrClose(out[4].head(len), phi, scale * ad)) << len;
    }
  EXPECT_EQ(variants, static_cast<int>(2 * lens.size()) * (1 + kernels::avx2() + kernels::avx512()));
  if (!kernels::avx512()) std::printf("no AVX-512F variant here (%s): not all variants checked\n", kernels::variant());
}

TEST(Kernels, FrictionDiagonalBlendsAreTheDensePassesOnTheDiagonals) {
  // blendFrictionDiagonals and blendMeanFrictionDiagonals on an n × 3n block: on the entries (j, b n + j) the bits
  // of the dense passes (dispatched) over the whole block; every other entry of out and copy left as it was. On
  // blocks of Φ_fric's structure (zeros off the diagonals, in the inputs and in out) the two give the same block.
  std::mt19937 rng(12);
  constexpr double kSentinel = 12345.0;
  for (int n = 1; n <= 9; ++n) {
    const long len = 3L * n * n;
    auto diag = [n](long k) { return (k / n) % n == k % n; };  // (j, b n + j): column b n + j, row j
    const MatrixX r = randomMatrix(static_cast<int>(len), 4, rng);
    const VectorX s = r.col(0), u = r.col(1), a = r.col(2), b = r.col(3);
    const double g = 0.00995;
    VectorX dense(len), dense_mean(len), dense_copy(len);
    kernels::blend(len, s.data(), u.data(), g, dense.data());
    kernels::blendMean(len, s.data(), a.data(), b.data(), g, dense_mean.data(), dense_copy.data());
    VectorX out = VectorX::Constant(len, kSentinel), mean = out, copy = out;
    kernels::blendFrictionDiagonals(n, s.data(), u.data(), g, out.data());
    kernels::blendMeanFrictionDiagonals(n, s.data(), a.data(), b.data(), g, mean.data(), copy.data());
    int on = 0;
    for (long k = 0; k < len; ++k) {
      if (diag(k)) {
        ++on;
        EXPECT_EQ(std::memcmp(&out[k], &dense[k], sizeof(double)), 0) << n << " entry " << k;
        EXPECT_EQ(std::memcmp(&mean[k], &dense_mean[k], sizeof(double)), 0) << n << " entry " << k;
        EXPECT_EQ(std::memcmp(&copy[k], &dense_mean[k], sizeof(double)), 0) << n << " entry " << k;
      } else {
        EXPECT_TRUE(out[k] == kSentinel && mean[k] == kSentinel && copy[k] == kSentinel) << n << " entry " << k;
      }
    }
    EXPECT_EQ(on, 3 * n);
    // Φ_fric's structure: +0 off the diagonals everywhere; then the two blocks are the same bits throughout.
    VectorX sz = s, uz = u, az = a, bz = b;
    for (long k = 0; k < len; ++k)
      if (!diag(k)) sz[k] = uz[k] = az[k] = bz[k] = 0.0;
    kernels::blend(len, sz.data(), uz.data(), g, dense.data());
    kernels::blendMean(len, sz.data(), az.data(), bz.data(), g, dense_mean.data(), dense_copy.data());
    out.setZero();
    mean.setZero();
    copy.setZero();
    kernels::blendFrictionDiagonals(n, sz.data(), uz.data(), g, out.data());
    kernels::blendMeanFrictionDiagonals(n, sz.data(), az.data(), bz.data(), g, mean.data(), copy.data());
    EXPECT_EQ(std::memcmp(out.data(), dense.data(), sizeof(double) * len), 0) << n;
    EXPECT_EQ(std::memcmp(mean.data(), dense_mean.data(), sizeof(double) * len), 0) << n;
    EXPECT_EQ(std::memcmp(copy.data(), dense_copy.data(), sizeof(double) * len), 0) << n;
  }
}

TEST(Kernels, CountBeyondVariantsAgree) {
  // The step's checks: entries beyond a bound, ±Inf and NaN counted alike by every variant, wherever they sit
  // (the full vectors and the tails), and nothing else counted (±bound itself, −0, the largest finite double);
  // bounds 0 (a subnormal beyond it, −0 not), +Inf (only NaN beyond) and negative (everything beyond) too, and the
  // double just above the bound (the AVX-512 variant compares magnitudes as integers).
  std::mt19937 rng(13);
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  const double big = std::numeric_limits<double>::max();
  int checked = 0, counted = 0;
  for (int len : {0, 1, 2, 3, 4, 5, 7, 8, 9, 15, 16, 17, 64, 448})
    for (int trial = 0; trial < 20; ++trial) {
      VectorX x = randomMatrix(len, 1, rng);
      std::uniform_int_distribution<int> pos(0, len > 0 ? len - 1 : 0), kind(0, 8);
      const int marks = len == 0 ? 0 : trial % 4;
      for (int i = 0; i < marks; ++i) {
        const double special[] = {inf, -inf, nan, std::nextafter(3.0, 4.0), -3.5, 3.0, -0.0, big, 4.9e-324};
        x[pos(rng)] = special[kind(rng)];  // bound 3: the first five are beyond
      }
      for (const double bound : {3.0, big, 0.0, inf, -1.0}) {
        long ref = 0;
        for (int k = 0; k < len; ++k) ref += !(std::abs(x[k]) <= bound);
        EXPECT_EQ(kernels::countBeyondGeneric(len, x.data(), bound), ref) << len;
        if (kernels::avx2()) {
          EXPECT_EQ(kernels::countBeyondAvx2(len, x.data(), bound), ref) << len;
        }
        if (kernels::avx512()) {
          EXPECT_EQ(kernels::countBeyondAvx512(len, x.data(), bound), ref) << len;
        }
        counted += ref > 0;
        EXPECT_EQ(kernels::countBeyond(len, x.data(), bound), ref) << len;
        ++checked;
      }
    }
  EXPECT_EQ(checked, 14 * 20 * 5);
  EXPECT_GT(counted, 150);  // most marked vectors have entries beyond the bound
}

TEST(Kernels, GemvColMajorEqualsEigen) {
  // y += A x and y = A x in Eigen's order: every variant gives the same bits, and those of Eigen's product in the
  // portable build (to a rounding where the compiler may fuse); rows with every tail, column counts on both sides
  // of Eigen's blocking at 128, a leading dimension larger than the rows; nothing past the rows is written.
  std::mt19937 rng(17);
  int cases = 0;
  for (int rows : {2, 3, 4, 5, 7, 8, 9, 12, 16, 17})  // one row: Eigen's dot product, left to Eigen (gemv)
    for (int cols : {1, 7, 64, 127, 128, 130, 200})
      for (const bool accumulate : {false, true}) {
        const MatrixX big = randomMatrix(rows + 3, cols, rng);
        const VectorX x = randomMatrix(cols, 1, rng), y0 = randomMatrix(rows + 4, 1, rng);
        VectorX ref = y0.head(rows);
        if (accumulate) ref.noalias() += big.topRows(rows) * x;
        else ref.noalias() = big.topRows(rows) * x;
        VectorX out[3] = {y0, y0, y0};
        const int lda = rows + 3;
        kernels::gemvColMajorGeneric(rows, cols, big.data(), lda, x.data(), out[0].data(), accumulate);
        if (kernels::avx2())
          kernels::gemvColMajorAvx2(rows, cols, big.data(), lda, x.data(), out[1].data(), accumulate);
        if (kernels::avx512())
          kernels::gemvColMajorAvx512(rows, cols, big.data(), lda, x.data(), out[2].data(), accumulate);
        for (int v = 0; v < 3; ++v) {
          if ((v == 1 && !kernels::avx2()) || (v == 2 && !kernels::avx512())) continue;
          ASSERT_TRUE(out[v].tail(4) == y0.tail(4)) << rows << "x" << cols << " variant " << v;
          ASSERT_TRUE(out[v] == out[0]) << rows << "x" << cols << " variant " << v;
        }
#if defined(__FMA__)
        EXPECT_LE((out[0].head(rows) - ref).cwiseAbs().maxCoeff(), 1e-15 * cols * 8) << rows << "x" << cols;
#else
        EXPECT_TRUE(out[0].head(rows) == ref) << rows << "x" << cols << (accumulate ? " +=" : " =");
#endif
        ++cases;
      }
  EXPECT_EQ(cases, 10 * 7 * 2);
  // The callers' dispatch (rank_update.hpp), one row included, on a matrix and on a block of rows.
  for (int rows : {1, 2, 7})
    for (int cols : {1, 64, 200}) {
      const MatrixX A = randomMatrix(rows, cols, rng);
      const VectorX x = randomMatrix(cols, 1, rng);
      VectorX y = randomMatrix(rows + 2, 1, rng), ref = y;
      kernels::gemv(A, x, y.head(rows), true);
      ref.head(rows).noalias() += A * x;
#if defined(__FMA__)
      EXPECT_LE((y - ref).cwiseAbs().maxCoeff(), 1e-15 * cols * 8) << rows << "x" << cols;
#else
      EXPECT_TRUE(y == ref) << rows << "x" << cols;
#endif
    }
}

TEST(Kernels, SymvLowerMatchesEigen) {
  if (!kernels::avx2()) GTEST_SKIP() << "no AVX2 variant here (" << kernels::variant() << ")";
  std::mt19937 rng(9);
  for (int N : {1, 2, 3, 4, 5, 7, 8, 9, 17, 64, 65, 70}) {
    MatrixX big = randomMatrix(N + 2, N, rng);  // leading dimension N + 2, garbage above the diagonal
    MatrixX A = big.topRows(N);
    A.triangularView<Eigen::StrictlyUpper>() = A.transpose();
    const VectorX x = randomMatrix(N, 1, rng);
    VectorX y(N);
    kernels::symvLowerAvx2(N, big.data(), N + 2, x.data(), y.data());
    const VectorX ref = A * x;
    EXPECT_LE((y - ref).cwiseAbs().maxCoeff(), 1e-14 * (1.0 + (A.cwiseAbs() * x.cwiseAbs()).maxCoeff())) << N;
  }
}

}  // namespace
}  // namespace rclrc
