// Reference trajectories: Fourier Task 1 and its excitation design, the CLIK lemniscate Task 2, the study.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <numbers>

#include "rclrc/dynamics/dynamics.hpp"
#include "rclrc/trajectories/common.hpp"
#include "rclrc/trajectories/study.hpp"
#include "alloc_guard.hpp"
#include "test_helpers.hpp"

using namespace rclrc;


namespace {

template <class T>
TrajectoryFunction asFunction(const T& traj) {
  return [&traj](double t, VectorX& q, VectorX& qd, VectorX& qdd) { traj.evaluate(t, q, qd, qdd); };
}

// Max over t of |q̇ - dq/dt| and |q̈ - dq̇/dt| (central differences with step h) at the given times.
template <class T>
std::pair<double, double> finiteDifferenceError(const T& traj, int n, const std::vector<double>& times,
                                                double h) {
  VectorX q(n), qd(n), qdd(n), qp(n), qdp(n), qddp(n), qm(n), qdm(n), qddm(n);
  double ev = 0.0, ea = 0.0;
  for (double t : times) {
    traj.evaluate(t, q, qd, qdd);
    traj.evaluate(t + h, qp, qdp, qddp);
    traj.evaluate(t - h, qm, qdm, qddm);
    ev = std::max(ev, ((qp - qm) / (2 * h) - qd).lpNorm<Eigen::Infinity>());
    ea = std::max(ea, ((qdp - qdm) / (2 * h) - qdd).lpNorm<Eigen::Infinity>());
  }
  return {ev, ea};
}

FourierTrajectory randomFourier(const Model& m, unsigned seed) {
  std::mt19937 rng(seed);
  const int n = m.dof();
  MatrixX a(n, 5), b(n, 5);
  for (int j = 0; j < n; ++j) {
    a.row(j) = test::randomVector(5, rng, 0.1).transpose();
    b.row(j) = test::randomVector(5, rng, 0.1).transpose();
  }
  return FourierTrajectory(m.home, test::randomVector(n, rng, 0.2), a, b, 0.15 * std::numbers::pi, 30.0, 3.0);
}

// Shortened Task 2 for fast tests (motion 3*3 + 2*2 + 0.5 = 13.5 s, then 4 s of rest for the nullspace motion
// to settle), centred off home to exercise the IK.
LemniscateOptions shortTask2() {
  LemniscateOptions o;
  o.amplitude = 0.1;
  o.slow_period = 3.0;
  o.fast_period = 2.0;
  o.ramp_time = 0.5;
  o.switch_time = 0.5;
  o.duration = 17.5;
  o.center_offset = Vec3(0.03, -0.02, 0.02);
  return o;
}

}  // namespace

TEST(Smoothstep, DerivativesAndEnds) {
  const double h = 1e-6;
  for (double u : {0.1, 0.37, 0.5, 0.81}) {
    const Smoothstep s = smoothstep5(u), sp = smoothstep5(u + h), sm = smoothstep5(u - h);
    EXPECT_NEAR((sp.s - sm.s) / (2 * h), s.ds, 1e-8);
    EXPECT_NEAR((sp.ds - sm.ds) / (2 * h), s.dds, 1e-7);
    EXPECT_NEAR((smoothstep5Integral(u + h) - smoothstep5Integral(u - h)) / (2 * h), s.s, 1e-9);
  }
  EXPECT_DOUBLE_EQ(smoothstep5Integral(1.0), 0.5);
  for (double u : {0.0, 1.0}) {
    EXPECT_DOUBLE_EQ(smoothstep5(u).ds, 0.0);
    EXPECT_DOUBLE_EQ(smoothstep5(u).dds, 0.0);
  }
}

TEST(FourierTrajectory, StartsAndEndsAtRestAndIsSweversInTheMiddle) {
  const Model m = Model::panda();
  const FourierTrajectory f = randomFourier(m, 5);
  VectorX q(7), qd(7), qdd(7);
  for (double t : {-1.0, 0.0, 30.0, 31.0}) {
    f.evaluate(t, q, qd, qdd);
    EXPECT_LT((q - m.home).norm(), 1e-15);
    EXPECT_LT(qd.norm(), 1e-15);
    EXPECT_LT(qdd.norm(), 1e-15);
  }
  // Swevers form on [T_r, T - T_r], written out directly.
  const double w = f.omega(), t = 12.3;
  f.evaluate(t, q, qd, qdd);
  for (int j = 0; j < 7; ++j) {
    double ref = m.home[j] + f.offset()[j], refd = 0.0;
    for (int l = 1; l <= 5; ++l) {
      ref +=
          f.a()(j, l - 1) / (w * l) * std::sin(w * l * t) - f.b()(j, l - 1) / (w * l) * std::cos(w * l * t);
      refd += f.a()(j, l - 1) * std::cos(w * l * t) + f.b()(j, l - 1) * std::sin(w * l * t);
    }
    EXPECT_NEAR(q[j], ref, 1e-14);
    EXPECT_NEAR(qd[j], refd, 1e-14);
  }
  // q̇ = dq/dt and q̈ = dq̇/dt everywhere, including inside the ramps and across their ends (q̈ continuous).
  const auto [ev, ea] =
      finiteDifferenceError(f, 7, {1e-4, 0.7, 2.999, 3.0, 3.001, 15.0, 27.0, 28.5, 29.9999}, 1e-5);
  EXPECT_LT(ev, 1e-8);
  EXPECT_LT(ea, 1e-5);  // the jerk jumps at the ramp ends (quintic envelope): O(h) central-difference error
  VectorX qdd2(7);
  for (double tj : {3.0, 27.0}) {
    f.evaluate(tj - 1e-9, q, qd, qdd);
    f.evaluate(tj + 1e-9, q, qd, qdd2);
    EXPECT_LT((qdd - qdd2).norm(), 1e-7);
  }
}

TEST(ExcitationDesign, RespectsLimitsKeepsTheBestAndIsDeterministic) {
  const Model m = Model::panda();
  ExcitationOptions o;
  o.candidates = 25;
  o.seed = 3;
  std::vector<double> seen;
  const ExcitationScorer recording = [&seen](const FourierTrajectory& f) {
    seen.push_back(minRmsVelocityScore(f));
    return seen.back();
  };
  const auto t0 = std::chrono::steady_clock::now();
  const ExcitationDesign d = designExcitingTrajectory(m, o, recording);
  std::printf("design of %d candidates: %.3f s, best #%d score %.4f rad/s\n", o.candidates,
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), d.best_index,
              d.score);
  ASSERT_EQ(seen.size(), 25u);
  EXPECT_DOUBLE_EQ(d.score, *std::max_element(seen.begin(), seen.end()));
  EXPECT_DOUBLE_EQ(d.score, seen[static_cast<std::size_t>(d.best_index)]);
  EXPECT_DOUBLE_EQ(minRmsVelocityScore(d.trajectory), d.score);
  EXPECT_DOUBLE_EQ(designExcitingTrajectory(m, o).score, d.score);
  // Scored on three threads: the same choice, bit for bit (the scorer is called concurrently).
  ExcitationOptions o3 = o;
  o3.threads = 3;
  const ExcitationDesign d3 = designExcitingTrajectory(m, o3);
  EXPECT_EQ(d3.best_index, d.best_index);
  EXPECT_EQ(d3.score, d.score);
  VectorX qa(7), qda(7), qdda(7), qb(7), qdb(7), qddb(7);
  for (double t : {0.0, 3.3, 17.0, 29.9}) {
    d.trajectory.evaluate(t, qa, qda, qdda);
    d3.trajectory.evaluate(t, qb, qdb, qddb);
    EXPECT_EQ(qa, qb);
    EXPECT_EQ(qdda, qddb);
  }
  o3.threads = 0;
  EXPECT_THROW(designExcitingTrajectory(m, o3), std::invalid_argument);
  // Limits on a grid 5x finer than the design grid.
  const LimitUsage u = measureLimitUsage(m, asFunction(d.trajectory), 0.0, 30.0, 1e-3);
  std::printf("Task 1: max |qd|/qd_max %.4f, max |qdd|/qdd_max %.4f, min position margin %.4f\n",
              u.max_velocity_ratio, u.max_acceleration_ratio, u.min_position_margin);
  EXPECT_LE(u.max_velocity_ratio, 0.5);
  EXPECT_LE(u.max_acceleration_ratio, 0.4);
  EXPECT_GE(u.min_position_margin, 0.1 - 1e-6);
  // Each joint is as large as allowed: one of its constraints is (nearly) active.
  VectorX q(7), qd(7), qdd(7), use = VectorX::Zero(7);
  for (int k = 0; k <= 30000; ++k) {
    d.trajectory.evaluate(k * 1e-3, q, qd, qdd);
    for (int j = 0; j < 7; ++j) {
      const double r = m.limits.q_max[j] - m.limits.q_min[j];
      const double pos = q[j] > m.home[j] ? (q[j] - m.home[j]) / (m.limits.q_max[j] - 0.1 * r - m.home[j])
                                          : (q[j] - m.home[j]) / (m.limits.q_min[j] + 0.1 * r - m.home[j]);
      use[j] = std::max({use[j], pos, std::abs(qd[j]) / (0.5 * m.limits.qd_max[j]),
                         std::abs(qdd[j]) / (0.4 * m.limits.qdd_max[j])});
    }
  }
  EXPECT_GT(use.minCoeff(), 0.995);
  EXPECT_LE(use.maxCoeff(), 1.0);
}

TEST(ExcitationDesign, WorksOnAnyChainAndRejectsMissingLimits) {
  Model r = test::randomChain(4, 8);
  r.finalize();
  EXPECT_THROW(designExcitingTrajectory(r), std::invalid_argument);
  r.limits.q_min = VectorX::Constant(4, -2.0);
  r.limits.q_max = VectorX::Constant(4, 1.5);
  r.limits.qd_max = VectorX::Constant(4, 1.0);
  r.limits.qdd_max = VectorX::Constant(4, 5.0);
  r.home = VectorX::Constant(4, -0.2);
  ExcitationOptions o;
  o.candidates = 5;
  o.harmonics = 3;
  o.duration = 20.0;
  const ExcitationDesign d = designExcitingTrajectory(r, o);
  EXPECT_EQ(d.trajectory.harmonics(), 3);
  const LimitUsage u = measureLimitUsage(r, asFunction(d.trajectory), 0.0, 20.0, 1e-3);
  EXPECT_LE(u.max_velocity_ratio, 0.5);
  EXPECT_LE(u.max_acceleration_ratio, 0.4);
  EXPECT_GE(u.min_position_margin, 0.1 - 1e-6);
}

TEST(Lemniscate, PhaseIsC2AndCoversFiveLoops) {
  const LemniscateTrajectory L(Model::panda(), shortTask2());
  double phi, dphi, ddphi;
  L.phase(L.motionEnd(), phi, dphi, ddphi);
  EXPECT_NEAR(phi, 10.0 * std::numbers::pi, 1e-12);
  EXPECT_EQ(dphi, 0.0);
  L.phase(0.0, phi, dphi, ddphi);
  EXPECT_EQ(phi + dphi + ddphi, 0.0);
  // Continuity of φ̈ at the segment boundaries and derivative consistency.
  const double bounds[] = {0.5, 9.0, 9.5, 13.0, 13.5};
  for (double tb : bounds) {
    double p1, d1, a1, p2, d2, a2;
    L.phase(tb - 1e-9, p1, d1, a1);
    L.phase(tb + 1e-9, p2, d2, a2);
    EXPECT_NEAR(a1, a2, 1e-7) << tb;
    EXPECT_NEAR(d1, d2, 1e-7) << tb;
  }
  for (double t : {0.2, 0.5, 3.3, 9.2, 9.5, 11.0, 13.2}) {
    const double h = 1e-5;
    double p, d, a, pp, dp, ap, pm, dm, am;
    L.phase(t, p, d, a);
    L.phase(t + h, pp, dp, ap);
    L.phase(t - h, pm, dm, am);
    EXPECT_NEAR((pp - pm) / (2 * h), d, 1e-8);
    EXPECT_NEAR((dp - dm) / (2 * h), a, 1e-6);
  }
  // Slow, then fast: φ̇ = 2π/3 in the slow loops and 2π/2 in the fast ones.
  L.phase(5.0, phi, dphi, ddphi);
  EXPECT_NEAR(dphi, 2.0 * std::numbers::pi / 3.0, 1e-14);
  L.phase(11.0, phi, dphi, ddphi);
  EXPECT_NEAR(dphi, std::numbers::pi, 1e-14);
}

TEST(Lemniscate, ClikTableFollowsThePathConsistentlyWithinLimits) {
  const Model m = Model::panda();
  const auto t0 = std::chrono::steady_clock::now();
  const LemniscateTrajectory L(m, shortTask2());
  std::printf("short Task 2 (17.5 s) build: %.3f s\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  Data d(m);
  // Start posture: flange at p_d(0) with R_d, off home, at rest with q̈ = 0.
  forwardKinematics(m, d, L.startPosture());
  EXPECT_LT((d.X_0f.translation() - L.center()).norm(), 1e-13);
  EXPECT_GT((L.startPosture() - m.home).norm(), 0.01);
  EXPECT_LT(L.tableQdd().col(0).norm(), 1e-9);
  std::printf("short Task 2 end residual %.2e\n", L.endResidual());
  EXPECT_LT(L.endResidual(), 1e-5);
  // FK of the table against the path, orientation constant.
  double perr = 0.0, oerr = 0.0;
  const MatrixX& Q = L.tableQ();
  for (Eigen::Index k = 0; k < Q.cols(); ++k) {
    forwardKinematics(m, d, Q.col(k));
    Vec3 p, v, a;
    L.path(static_cast<double>(k) * 1e-3, p, v, a);
    perr = std::max(perr, (d.X_0f.translation() - p).norm());
    oerr = std::max(oerr, Eigen::AngleAxisd(L.orientation() * d.X_0f.rotation().transpose()).angle());
  }
  std::printf("CLIK: max path error %.3e m, max orientation error %.3e rad\n", perr, oerr);
  EXPECT_LT(perr, 1e-6);
  EXPECT_LT(oerr, 1e-6);
  // q̇ ≈ dq/dt and q̈ ≈ dq̇/dt on the table (central differences, error ~ h² q⃛ / 6).
  const MatrixX& Qd = L.tableQd();
  const MatrixX& Qdd = L.tableQdd();
  double ev = 0.0, ea = 0.0;
  for (Eigen::Index k = 1; k + 1 < Q.cols(); ++k) {
    ev = std::max(ev, ((Q.col(k + 1) - Q.col(k - 1)) / 2e-3 - Qd.col(k)).lpNorm<Eigen::Infinity>());
    ea = std::max(ea, ((Qd.col(k + 1) - Qd.col(k - 1)) / 2e-3 - Qdd.col(k)).lpNorm<Eigen::Infinity>());
  }
  std::printf("table consistency: max |qd - dq/dt| %.2e rad/s, max |qdd - dqd/dt| %.2e rad/s^2\n", ev, ea);
  EXPECT_LT(ev, 1e-5);
  EXPECT_LT(ea, 1e-4);
  // Between samples the interpolant is C² and consistent too.
  const auto [iv, ia] = finiteDifferenceError(L, 7, {0.0004, 3.21237, 9.4999, 12.3456}, 1e-6);
  EXPECT_LT(iv, 1e-7);
  EXPECT_LT(ia, 1e-5);
  const LimitUsage u = measureLimitUsage(m, asFunction(L), 0.0, L.duration(), 1e-3);
  EXPECT_GT(u.min_position_margin, 0.0);
  EXPECT_LT(u.max_velocity_ratio, 1.0);
  EXPECT_LT(u.max_acceleration_ratio, 1.0);
}

TEST(Lemniscate, RejectsShortChainsAndBadSchedules) {
  Model r = test::randomChain(5, 2);
  r.finalize();
  EXPECT_THROW(LemniscateTrajectory(r, shortTask2()), std::invalid_argument);
  LemniscateOptions o = shortTask2();
  o.duration = 13.0;
  EXPECT_THROW(LemniscateTrajectory(Model::panda(), o), std::invalid_argument);
}

// A study schedule around a 30 s Task 1 and shortTask2(): transition 33-37 s, Task 2 from 40 s.
static StudyOptions shortSchedule() {
  StudyOptions so;
  so.transition_start = 33.0;
  so.transition_duration = 4.0;
  so.task2_start = 40.0;
  return so;
}

TEST(StudyTrajectory, TransitionScheduleIsC2AndAllocationFree) {
  const Model m = Model::panda();
  const FourierTrajectory f = randomFourier(m, 9);
  StudyOptions so = shortSchedule();
  const StudyTrajectory S(m, f, shortTask2(), so);
  EXPECT_DOUBLE_EQ(S.duration(), 57.5);
  VectorX q(7), qd(7), qdd(7);
  S.evaluate(0.0, q, qd, qdd);
  EXPECT_EQ(q, m.home);
  S.evaluate(40.0, q, qd, qdd);
  EXPECT_LT((q - S.task2().startPosture()).norm(), 1e-15);
  const auto [ev, ea] = finiteDifferenceError(S, 7, {30.0, 33.0, 34.5, 37.0, 40.0, 45.0}, 1e-5);
  EXPECT_LT(ev, 1e-7);
  EXPECT_LT(ea, 1e-5);
  const LimitUsage u = measureLimitUsage(m, asFunction(S), 0.0, 60.0, 1e-3);
  std::printf("short study: max qdd jump between 1 ms samples %.3e rad/s^2\n", u.max_acceleration_jump);
  EXPECT_LT(u.max_acceleration_jump, 0.05);  // jerk x 1 ms of the fast short loops; a step would be >> 0.05
  VectorX qdd2(7);
  for (double tj : {30.0, 33.0, 37.0, 40.0, 57.5}) {
    S.evaluate(tj - 1e-7, q, qd, qdd);
    S.evaluate(tj + 1e-7, q, qd, qdd2);
    EXPECT_LT((qdd - qdd2).lpNorm<Eigen::Infinity>(), 1e-5) << "at t = " << tj;
  }
  {
    rclrc::test::AllocGuard guard;
    for (double t = -1.0; t < 60.0; t += 0.0137) S.evaluate(t, q, qd, qdd);
    EXPECT_EQ(guard.count(), 0);
  }
}

TEST(StudyTrajectory, ATask2BuiltBeforehandGivesTheSameSchedule) {
  // rclrc reproduce builds Task 2 beside the Task 1 design and hands it over: the same bits as building it here.
  const Model m = Model::panda();
  const FourierTrajectory f = randomFourier(m, 9);
  StudyOptions so = shortSchedule();
  const StudyTrajectory A(m, f, shortTask2(), so);
  const StudyTrajectory B(f, LemniscateTrajectory(m, shortTask2()), so);
  EXPECT_EQ(A.duration(), B.duration());
  VectorX qa(7), qda(7), qdda(7), qb(7), qdb(7), qddb(7);
  for (double t = -1.0; t < 60.0; t += 0.0137) {
    A.evaluate(t, qa, qda, qdda);
    B.evaluate(t, qb, qdb, qddb);
    ASSERT_TRUE(qa == qb && qda == qdb && qdda == qddb) << "at t = " << t;
  }
  // The same checks as the other constructor: the schedule, and the two tasks' joint counts.
  so.transition_start = 20.0;  // before Task 1 ends
  EXPECT_THROW(StudyTrajectory(f, LemniscateTrajectory(m, shortTask2()), so), std::invalid_argument);
  EXPECT_THROW(StudyTrajectory(f, LemniscateTrajectory()), std::invalid_argument);  // no Task 2: 0 joints
}

TEST(StudyTrajectory, FullScheduleWithDesignedTask1) {
  const Model m = Model::panda();
  ExcitationOptions eo;
  eo.candidates = 20;
  const auto t0 = std::chrono::steady_clock::now();
  const ExcitationDesign d = designExcitingTrajectory(m, eo);
  const auto t1 = std::chrono::steady_clock::now();
  const StudyTrajectory S(m, d.trajectory);
  const auto t2 = std::chrono::steady_clock::now();
  std::printf("build: Task 1 design (20 candidates) %.3f s, study with Task 2 %.3f s\n",
              std::chrono::duration<double>(t1 - t0).count(), std::chrono::duration<double>(t2 - t1).count());
  EXPECT_DOUBLE_EQ(S.duration(), 150.0);
  const LimitUsage u = measureLimitUsage(m, asFunction(S), 0.0, 151.0, 1e-3);
  std::printf(
      "study: max |qd|/qd_max %.4f (joint %d), max |qdd|/qdd_max %.4f (joint %d), min position margin "
      "%.4f, max qdd jump per 1 ms %.3e\n",
      u.max_velocity_ratio, u.worst_velocity_joint + 1, u.max_acceleration_ratio,
      u.worst_acceleration_joint + 1, u.min_position_margin, u.max_acceleration_jump);
  EXPECT_LE(u.max_velocity_ratio, 0.5);
  EXPECT_LE(u.max_acceleration_ratio, 0.4);
  EXPECT_LT(u.max_acceleration_jump, 0.03);
  // No jump of q̈ at the junctions: 30 s, the transition ends, 100 s, the end of Task 2.
  VectorX q(7), qd(7), qdd(7), qdd2(7);
  for (double tj : {30.0, 80.0, 95.0, 100.0, 150.0}) {
    S.evaluate(tj - 1e-7, q, qd, qdd);
    S.evaluate(tj + 1e-7, q, qd, qdd2);
    EXPECT_LT((qdd - qdd2).lpNorm<Eigen::Infinity>(), 1e-6) << "at t = " << tj;
  }
  // Task 2 ends at rest.
  std::printf("Task 2 end residual %.2e\n", S.task2().endResidual());
  EXPECT_LT(S.task2().endResidual(), 1e-9);
  S.evaluate(150.0 - 1e-3, q, qd, qdd);
  EXPECT_LT(qd.norm(), 1e-9);
  EXPECT_LT(qdd.norm(), 1e-9);
}

// Task 1 from each built-in arm's limits (the Gen3's continuous joints bounded by velocity and acceleration
// only), and the whole schedule of the iiwa (Task 2 around its home) inside the joint limits.
TEST(ExcitationDesign, BuiltinArmsWithinTheirLimits) {
  for (const char* arm : {"ur5e", "iiwa14", "gen3"}) {
    SCOPED_TRACE(arm);
    const Model m = Model::fromName(arm);
    const int n = m.dof();
    ExcitationOptions o;
    o.candidates = 5;
    const ExcitationDesign d = designExcitingTrajectory(m, o);
    const LimitUsage u = measureLimitUsage(m, asFunction(d.trajectory), 0.0, 30.0, 1e-3);
    EXPECT_LE(u.max_velocity_ratio, 0.5);
    EXPECT_LE(u.max_acceleration_ratio, 0.4);
    VectorX q(n), qd(n), qdd(n);
    double worst = 0.0, moved = 0.0;
    for (int k = 0; k <= 30000; ++k) {
      d.trajectory.evaluate(k * 1e-3, q, qd, qdd);
      for (int j = 0; j < n; ++j) {
        moved = std::max(moved, std::abs(q[j] - m.home[j]));
        const double r = m.limits.q_max[j] - m.limits.q_min[j];
        if (!std::isfinite(r)) continue;  // continuous joint
        worst = std::max(worst, std::abs(q[j] - 0.5 * (m.limits.q_max[j] + m.limits.q_min[j])) / (0.5 * r));
      }
    }
    EXPECT_LE(worst, 0.8 + 1e-6);  // inside the limits shrunk by 10 % of the range on each side
    EXPECT_GT(moved, 0.1);
    if (std::string(arm) != "iiwa14") continue;
    const StudyTrajectory S(m, d.trajectory);
    double worst_study = 0.0;
    for (int k = 0; k <= 150000; k += 2) {
      S.evaluate(k * 1e-3, q, qd, qdd);
      for (int j = 0; j < n; ++j)
        worst_study = std::max(worst_study, std::abs(q[j]) / m.limits.q_max[j]);  // symmetric limits
    }
    std::printf("iiwa14 study: max |q_j| / q_max,j = %.3f\n", worst_study);
    EXPECT_LT(worst_study, 1.0);
  }
}
