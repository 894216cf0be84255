// The AVX2 + FMA kernels (src/learning/kernels.hpp) against Eigen: the rank update of a lower triangle and the
// Cholesky solve, on random data with fixed seeds, for sizes that exercise every masked head and tail, leading
// dimensions larger than the sizes, and the untouched strict upper triangle. Skipped where the CPU (or the
// build, RCLRC_SIMD_DISPATCH=OFF, or RCLRC_SIMD=generic) has no AVX2 variant.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <random>

#include "../src/learning/kernels.hpp"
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
  int cases = 0;
  for (int N : {1, 2, 3, 4, 5, 7, 8, 15, 16, 17, 31, 33, 64, 65, 70})
    for (int n : {1, 2, 6, 7, 12}) {
      if (n * N > kernels::kSyrkMaxScratch) continue;
      const MatrixX Pbig = randomMatrix(n + 3, N, rng);  // Φ = its first n rows: leading dimension n + 3
      const MatrixX P = Pbig.topRows(n);
      MatrixX Cbig = randomMatrix(N + 5, N, rng), ref = Cbig.topRows(N);
      const MatrixX before = Cbig;
      ref.selfadjointView<Eigen::Lower>().rankUpdate(P.transpose(), 0.37);
      kernels::syrkLowerAvx2(N, n, 0.37, Pbig.data(), n + 3, Cbig.data(), N + 5);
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
    kernels::cholSolveAvx2(N, Lbig.data(), N + 2, x.data());
    const VectorX ref = A.llt().solve(b);
    EXPECT_LE((x - ref).norm(), 1e-13 * ref.norm()) << N;
    EXPECT_LE((A * x - b).norm(), 1e-12 * b.norm()) << N;
  }
}

}  // namespace
}  // namespace rclrc
