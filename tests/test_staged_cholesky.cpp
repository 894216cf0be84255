// StagedCholesky: the factor equals Eigen's LLT for every stage split, the stage plan is balanced and
// complete, failure certifies λ_min ≤ shift, and no method allocates.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <limits>
#include <random>

#include "alloc_guard.hpp"
#include "rclrc/learning/staged_cholesky.hpp"

using namespace rclrc;
using State = StagedCholesky::State;

namespace {

MatrixX randomSpd(int N, unsigned seed, double cond = 1e4) {
  std::srand(seed);
  const Eigen::HouseholderQR<MatrixX> qr(MatrixX::Random(N, N));
  const MatrixX Q = qr.householderQ();
  const VectorX d = VectorX::LinSpaced(N, 0.0, std::log(cond)).array().exp();
  return Q * d.asDiagonal() * Q.transpose();
}

}  // namespace

TEST(StagedCholesky, FactorEqualsLltForAnySplit) {
  for (const int N : {1, 5, 8, 9, 17, 64, 65}) {
    const MatrixX A = randomSpd(N, 10 + N);
    const double shift = 0.25;  // below λ_min = 1
    const MatrixX As = A - shift * MatrixX::Identity(N, N);
    const Eigen::LLT<MatrixX> ref(As);
    const MatrixX Lref = ref.matrixL();
    const VectorX b = VectorX::LinSpaced(N, -1.0, 2.0);
    for (const int stages : {1, 2, 3, 4, 7, 100}) {
      for (const int panel : {1, 3, 8, 16}) {
        StagedCholesky c(N, stages, panel);
        EXPECT_GE(c.stages(), 1);
        EXPECT_LE(c.stages(), std::min(stages, (N + panel - 1) / panel));
        // A full matrix with garbage in the strict upper triangle: only the lower one may be read.
        MatrixX Ag = A;
        Ag.triangularView<Eigen::StrictlyUpper>().setConstant(1e300);
        c.start(Ag, shift);
        for (int s = 1; s < c.stages(); ++s) {
          EXPECT_EQ(c.advance(), State::Factoring) << N << " " << stages << " " << panel;
          EXPECT_EQ(c.stagesDone(), s);
        }
        ASSERT_EQ(c.advance(), State::Ready) << N << " " << stages << " " << panel;
        EXPECT_EQ(c.advance(), State::Ready);  // no-op once done
        const MatrixX L = c.matrixL().triangularView<Eigen::Lower>();
        EXPECT_LE((L - Lref).cwiseAbs().maxCoeff(), 1e-12 * Lref.cwiseAbs().maxCoeff())
            << N << " " << stages << " " << panel;
        VectorX x = b;
        c.solveInPlace(x);
        EXPECT_LE((As * x - b).norm(), 1e-10 * b.norm() * 1e4) << N;
      }
    }
  }
}

TEST(StagedCholesky, InverseStagesFormLInverse) {
  // start(A, s, true): the factor is ready after its stages, as without the flag, and solves by substitution;
  // advanceInverse() then forms Z = L⁻¹ in inverseStages() stages (where the AVX2 kernels are present), which
  // equals Eigen's L⁻¹, after which the solve goes through Z and agrees with the substitutions to rounding.
  for (const int N : {1, 5, 8, 9, 17, 64, 65}) {
    const MatrixX A = randomSpd(N, 20 + N);
    const VectorX b = VectorX::LinSpaced(N, -1.0, 2.0);
    for (const int stages : {1, 2, 4, 100}) {
      StagedCholesky c(N, stages, 8, true), plain(N, stages);
      EXPECT_EQ(plain.inverseStages(), 0);  // not inverse-capable: no L⁻¹ buffer, the flag is ignored
      plain.start(A, 0.0, true);
      ASSERT_EQ(plain.finish(), State::Ready);
      EXPECT_FALSE(plain.inversePending());
      VectorX xref = b;
      plain.solveInPlace(xref);
      const int inv = c.inverseStages();
      c.start(A, 0.0, true);
      EXPECT_FALSE(c.inversePending());  // not before the factor is ready
      c.advanceInverse();                // a no-op then
      EXPECT_EQ(c.inverseStagesDone(), 0);
      for (int s = 1; s < c.stages(); ++s) ASSERT_EQ(c.advance(), State::Factoring);
      ASSERT_EQ(c.advance(), State::Ready) << N;
      VectorX x0 = b;  // ready, no inverse yet: the substitutions, bit for bit
      c.solveInPlace(x0);
      EXPECT_TRUE(x0 == xref) << N;
      if (inv == 0) {  // no AVX2 kernels: the inverse is never formed
        EXPECT_FALSE(c.inversePending());
        EXPECT_FALSE(c.hasInverse());
        continue;
      }
      EXPECT_LE(inv, std::min(c.stages(), (N + 7) / 8));
      for (int s = 0; s < inv; ++s) {
        ASSERT_TRUE(c.inversePending()) << N << " " << s;
        EXPECT_FALSE(c.hasInverse());
        c.advanceInverse();
        EXPECT_EQ(c.inverseStagesDone(), s + 1);
      }
      EXPECT_FALSE(c.inversePending());
      ASSERT_TRUE(c.hasInverse());
      const MatrixX L = c.matrixL().triangularView<Eigen::Lower>();
      const MatrixX Zref = L.triangularView<Eigen::Lower>().solve(MatrixX::Identity(N, N));
      EXPECT_LE((c.inverseL() - Zref).cwiseAbs().maxCoeff(), 1e-12 * Zref.cwiseAbs().maxCoeff()) << N;
      VectorX x = b;
      c.solveInPlace(x);
      EXPECT_LE((x - xref).norm(), 1e-9 * xref.norm()) << N;  // cond(A) = 1e4
      EXPECT_LE((A * x - b).norm(), 1e-10 * b.norm() * 1e4) << N;
      // A restart drops the inverse: the substitutions again, bit for bit.
      c.start(A);
      EXPECT_FALSE(c.hasInverse());
      ASSERT_EQ(c.finish(), State::Ready);
      EXPECT_FALSE(c.inversePending());
      VectorX x3 = b;
      c.solveInPlace(x3);
      EXPECT_TRUE(x3 == xref) << N;
    }
  }
}

TEST(StagedCholesky, DeferredInverseStagesAreTheStagesBitForBit) {
  // advanceInverse(true) counts a stage that does not complete L⁻¹ without forming its columns (they are left as
  // they were); the next call that is not deferred, or that completes L⁻¹, forms them. For every pattern of
  // deferred stages: inverseStagesDone() and hasInverse() after each call, and Z and the solve once complete,
  // are those of the stages run one by one, bit for bit; a restart or a swap drops the deferred work.
  for (const int N : {1, 5, 8, 9, 17, 64, 65}) {
    const MatrixX A = randomSpd(N, 30 + N);
    const VectorX b = VectorX::LinSpaced(N, -1.0, 2.0);
    for (const int stages : {1, 2, 4, 100}) {
      StagedCholesky ref(N, stages, 8, true);
      const int inv = ref.inverseStages();
      if (inv == 0) continue;  // no AVX2 kernels: no inverse to defer
      ref.start(A, 0.0, true);
      ASSERT_EQ(ref.finish(), State::Ready);
      while (ref.inversePending()) ref.advanceInverse();
      VectorX xref = b;
      ref.solveInPlace(xref);
      for (unsigned pattern = 0; pattern < (1u << inv); ++pattern) {
        StagedCholesky c(N, stages, 8, true);
        c.start(A, 0.0, true);
        ASSERT_EQ(c.finish(), State::Ready);
        bool owed = false;
        for (int s = 0; s < inv; ++s) {
          const bool defer = (pattern >> s) & 1u;
          const MatrixX before = c.inverseL();
          c.advanceInverse(defer);
          ASSERT_EQ(c.inverseStagesDone(), s + 1) << N << " " << pattern;
          EXPECT_EQ(c.hasInverse(), s + 1 == inv) << N << " " << pattern;
          if (defer && s + 1 < inv) {
            EXPECT_TRUE(c.inverseL() == before) << N << " " << pattern << " " << s;  // nothing formed
            owed = true;
          } else {
            owed = false;
          }
        }
        EXPECT_FALSE(owed);
        ASSERT_TRUE(c.hasInverse());
        EXPECT_TRUE(c.inverseL() == ref.inverseL()) << N << " " << stages << " " << pattern;
        VectorX x = b;
        c.solveInPlace(x);
        EXPECT_TRUE(x == xref) << N << " " << stages << " " << pattern;
      }
      // Deferred stages, then a restart: the new factor's inverse as if none had been deferred.
      StagedCholesky c(N, stages, 8, true), other(N, stages, 8, true);
      c.start(2.0 * A, 0.0, true);
      ASSERT_EQ(c.finish(), State::Ready);
      for (int s = 0; s + 1 < inv; ++s) c.advanceInverse(true);
      std::swap(c, other);  // the deferred one moves to `other`; `c` is the empty one
      other.start(A, 0.0, true);
      ASSERT_EQ(other.finish(), State::Ready);
      EXPECT_FALSE(other.hasInverse());
      while (other.inversePending()) other.advanceInverse();
      EXPECT_TRUE(other.inverseL() == ref.inverseL()) << N << " " << stages;
    }
  }
}

TEST(StagedCholesky, InversePlanIsBalancedByColumns) {
  // min(stages(), ⌈N/8⌉) inverse stages (the count decides when L⁻¹ is complete), covering the columns once, each
  // within one column's work of its share (column c ≈ (N − c)² / 2 multiply-adds); and any split forms the same
  // Z bit for bit, since each column is formed from L alone: Z of a 1-stage factor equals Z of a many-stage one.
  for (const int N : {1, 5, 8, 9, 17, 64, 65, 200, 512})
    for (const int stages : {1, 2, 3, 4, 6, 100}) {
      const StagedCholesky c(N, stages, 8, true);
      if (c.inverseStages() == 0) continue;  // no AVX2 kernels
      ASSERT_EQ(c.inverseStages(), std::min(c.stages(), (N + 7) / 8)) << N << " " << stages;
      const auto& ends = c.inverseStageEnds();
      EXPECT_EQ(ends.back(), N);
      double total = 0.0;
      for (int k = 0; k < N; ++k) total += double(N - k) * (N - k);
      const double share = total / c.inverseStages();
      for (std::size_t s = 0; s < ends.size(); ++s) {
        const int begin = s ? ends[s - 1] : 0;
        ASSERT_GT(ends[s], begin) << N << " " << stages;
        double w = 0.0;
        for (int k = begin; k < ends[s]; ++k) w += double(N - k) * (N - k);
        EXPECT_LE(w, share + double(N) * N) << N << " " << stages << " stage " << s;
      }
    }
  for (const int N : {9, 17, 64, 65}) {
    const MatrixX A = randomSpd(N, 50 + N);
    StagedCholesky one(N, 1, 8, true), many(N, 100, 8, true);
    if (one.inverseStages() == 0) continue;
    for (StagedCholesky* c : {&one, &many}) {
      c->start(A, 0.0, true);
      ASSERT_EQ(c->finish(), State::Ready);
      while (c->inversePending()) c->advanceInverse();
      ASSERT_TRUE(c->hasInverse());
    }
    ASSERT_TRUE(one.matrixL().triangularView<Eigen::Lower>().toDenseMatrix() ==
                many.matrixL().triangularView<Eigen::Lower>().toDenseMatrix());
    EXPECT_TRUE(one.inverseL() == many.inverseL()) << N;
  }
}

TEST(StagedCholesky, StagePlanCoversEveryPanelOnce) {
  for (const int N : {1, 7, 64, 100})
    for (const int stages : {1, 2, 4, 6, 50})
      for (const int panel : {1, 8}) {
        const StagedCholesky c(N, stages, panel);
        const auto& ends = c.stageEnds();
        ASSERT_EQ(static_cast<int>(ends.size()), c.stages());
        EXPECT_EQ(c.stages(), std::min(stages, (N + panel - 1) / panel))
            << N << " " << stages << " " << panel;
        EXPECT_EQ(ends.back(), N);
        for (std::size_t s = 0; s < ends.size(); ++s) {
          EXPECT_GT(ends[s], s ? ends[s - 1] : 0);
          if (ends[s] != N) {
            EXPECT_EQ(ends[s] % panel, 0);
          }
        }
      }
}

TEST(StagedCholesky, StagePlanHasTheLeastHeaviestStage) {
  // The split's heaviest stage (panelCost, start()'s copy in the first) against every contiguous split of the
  // panels into as many non-empty stages (brute force over the cut positions).
  for (const int N : {7, 40, 64, 100})
    for (const int stages : {1, 2, 3, 4, 6}) {
      const int panel = 8, P = (N + panel - 1) / panel;
      const StagedCholesky c(N, stages, panel);
      const int S = c.stages();
      std::vector<double> cost(static_cast<std::size_t>(P));
      for (int p = 0; p < P; ++p)
        cost[static_cast<std::size_t>(p)] = StagedCholesky::panelCost(N, p * panel, std::min(panel, N - p * panel)) +
                                            (p == 0 ? StagedCholesky::startCost(N) : 0.0);
      auto heaviest = [&](const std::vector<int>& ends_panels) {  // stage s covers panels [ends[s-1], ends[s])
        double w = 0.0;
        for (std::size_t s = 0; s < ends_panels.size(); ++s) {
          double sum = 0.0;
          for (int p = s ? ends_panels[s - 1] : 0; p < ends_panels[s]; ++p) sum += cost[static_cast<std::size_t>(p)];
          w = std::max(w, sum);
        }
        return w;
      };
      std::vector<int> plan;
      for (int e : c.stageEnds()) plan.push_back((e + panel - 1) / panel);
      const double mine = heaviest(plan);
      // All splits: S - 1 cuts among the P - 1 inner boundaries, by a bit mask.
      double best = std::numeric_limits<double>::infinity();
      for (unsigned mask = 0; mask < (1u << (P - 1)); ++mask) {
        if (__builtin_popcount(mask) != S - 1) continue;
        std::vector<int> ends;
        for (int b = 1; b < P; ++b)
          if (mask & (1u << (b - 1))) ends.push_back(b);
        ends.push_back(P);
        best = std::min(best, heaviest(ends));
      }
      EXPECT_LE(mine, best * (1.0 + 1e-12)) << N << " " << stages;  // the plan sums by prefixes: to rounding
    }
  // The Panda's estimate (N = 64) in 4 stages of 8-column panels: the per-panel times are flat (the fixed costs
  // and the solve below outweigh the update), and the first stage also runs start()'s copy, so it holds one panel.
  const StagedCholesky c(64, 4);
  ASSERT_EQ(c.stages(), 4);
  EXPECT_EQ(c.stageEnds(), (std::vector<int>{8, 24, 40, 64}));
}

TEST(StagedCholesky, FailsIffShiftReachesLambdaMin) {
  const int N = 40;
  const MatrixX A = randomSpd(N, 3, 100.0);  // λ_min = 1
  for (const int stages : {1, 4}) {
    StagedCholesky c(N, stages);
    c.start(A, 1.0 + 1e-6);
    EXPECT_EQ(c.finish(), State::Failed);
    EXPECT_FALSE(c.ready());
    EXPECT_EQ(c.advance(), State::Failed);  // stays failed until restarted
    c.start(A, 1.0 - 1e-6);
    EXPECT_EQ(c.finish(), State::Ready);
    c.start(A, 200.0);  // far above λ_max: the first pivot fails, in the first stage
    EXPECT_EQ(c.advance(), State::Failed);
  }
  // Non-finite input fails, never reports Ready.
  MatrixX B = A;
  B(20, 10) = std::numeric_limits<double>::quiet_NaN();
  StagedCholesky c(N, 3);
  c.start(B, 0.0);
  EXPECT_EQ(c.finish(), State::Failed);
}

TEST(StagedCholesky, NoAllocStartAdvanceSolveAndSwap) {
  const int N = 64;
  const MatrixX A = randomSpd(N, 8);
  StagedCholesky a(N, 4, 8, true), b(N, 4, 8, true);
  VectorX x = VectorX::Ones(N);
  long allocations = 0;
  {
    test::AllocGuard guard;
    for (int r = 0; r < 10; ++r) {
      a.start(A, 0.5, r % 2 == 1);  // every other one with L⁻¹
      while (a.advance() == State::Factoring) {
      }
      while (a.inversePending()) a.advanceInverse();
      a.solveInPlace(x);
      std::swap(a, b);
    }
    allocations = guard.count();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_TRUE(x.allFinite());
}
