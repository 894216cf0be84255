// Bounded fuzz test (issue 13): mutations of models/panda.yaml, tests/data/panda.urdf, a controller config and a
// joint log (CSV) through the loaders. Fixed seed, fixed counts (about 10-20 s). Each batch runs in a child process with an
// alarm, so a crash or a hang is reported as such; in the child every input must either load or throw
// LoadError, and every accepted model must pass the checks of validateModel (re-done independently here).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "rclrc/control/config.hpp"
#include "rclrc/identification/log.hpp"
#include "rclrc/dynamics/dynamics.hpp"
#include "rclrc/model/loaders.hpp"
#include "rclrc/regressors/base_parameters.hpp"

namespace rclrc {
namespace {

std::string readAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// One random edit: the ways a file goes wrong by hand or on disk.
std::string mutate(std::string t, std::mt19937& rng) {
  static const std::vector<std::string> kTokens = {
      "1e308", "-1e308", "1e-300", "nan", ".nan", ".inf", "-.inf", "-1", "0", "abc", "1e300", "-0.0",
      "\"", "'", "<", ">", "/>", "{", "}", "[", "]", ":", "\n---\n", "- ", "&a", "*a", "\xff\xfe", ",", "\n"};
  auto pick = [&](std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng); };
  if (t.empty()) return kTokens[pick(kTokens.size())];
  const std::size_t at = pick(t.size());
  switch (pick(7)) {
    case 0:  // a number replaced by an extreme or invalid token
    {
      std::size_t b = t.find_first_of("0123456789", at);
      if (b == std::string::npos) b = at;
      std::size_t e = t.find_first_not_of("0123456789.e-+", b);
      if (e == std::string::npos) e = t.size();
      return t.replace(b, e - b, kTokens[pick(12)]);
    }
    case 1:  // a token inserted
      return t.insert(at, kTokens[pick(kTokens.size())]);
    case 2:  // a range deleted
      return t.erase(at, 1 + pick(40));
    case 3:  // a range duplicated (repeated keys, elements, joints)
    {
      const std::size_t len = std::min<std::size_t>(1 + pick(200), t.size() - at);
      return t.insert(at, t.substr(at, len));
    }
    case 4:  // one byte flipped
      t[at] = static_cast<char>(t[at] ^ (1 << pick(8)));
      return t;
    case 5:  // truncated
      return t.substr(0, at);
    default:  // a digit changed
    {
      const std::size_t b = t.find_first_of("0123456789", at);
      if (b != std::string::npos) t[b] = static_cast<char>('0' + pick(10));
      return t;
    }
  }
}

// The checks of item 9, independently of validateModel's code.
std::string modelProblem(const Model& m) {
  if (m.dof() < 1) return "no joints";
  if (!m.linkParameters().allFinite() || !m.frictionParameters().allFinite()) return "non-finite parameters";
  Data d(m);
  const MatrixX& M = crba(m, d, m.home);
  if (!M.allFinite()) return "non-finite M(home)";
  if (Eigen::LLT<MatrixX>(M).info() != Eigen::Success) return "M(home) not positive definite";
  if (!gravityTorque(m, d, m.home).allFinite()) return "non-finite G(home)";
  return "";
}

// A small joint log in the CSV format of docs/logs.md (3 joints, 60 samples, an extra ignored column).
std::string logText() {
  std::string t = "t,q1,q2,q3,qd1,qd2,qd3,tau1,tau2,tau3,note\n";
  char line[256];
  for (int k = 0; k < 60; ++k) {
    const double s = 1e-3 * k;
    std::snprintf(line, sizeof line, "%.4f,%.6f,%.6f,%.6f,%.5f,%.5f,%.5f,%.4f,%.4f,%.4f,%d\n", s, std::sin(s),
                  0.5 * s, -s, std::cos(s), 0.5, -1.0, 2.0 + s, -3.5, 0.25 * k, k % 3);
    t += line;
  }
  return t;
}

// What an accepted log promises (log.hpp), checked independently of the reader.
std::string logProblem(const JointLog& log) {
  const Eigen::Index K = log.t.size();
  if (K < 1 || log.dof() < 1) return "no samples or no joints";
  if (log.q.rows() != K || log.qd.rows() != K || log.tau.rows() != K || log.qd.cols() != log.dof() ||
      log.tau.cols() != log.dof())
    return "inconsistent sizes";
  if (!log.t.allFinite() || !log.q.allFinite() || !log.qd.allFinite() || !log.tau.allFinite())
    return "non-finite values";
  for (Eigen::Index k = 1; k < K; ++k)
    if (!(log.t[k] > log.t[k - 1])) return "time not strictly increasing";
  return "";
}

struct Target {
  const char* name;
  std::string seed_text;
  std::function<void(const std::string&)> load;  // throws LoadError or returns after its own checks
};

// Runs `count` mutations of `target` from `seed` in a child process; returns "" or what went wrong.
std::string runBatch(const Target& target, unsigned seed, int count, int alarm_s) {
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = fork();
  if (pid == 0) {
    alarm(static_cast<unsigned>(alarm_s));  // a hang ends the child with SIGALRM
    std::mt19937 rng(seed);
    for (int i = 0; i < count; ++i) {
      std::string text = target.seed_text;
      const int edits = 1 + static_cast<int>(rng() % 3);
      for (int e = 0; e < edits; ++e) text = mutate(text, rng);
      try {
        target.load(text);
      } catch (const LoadError&) {
        // expected for most mutations
      } catch (const std::exception& ex) {
        std::fprintf(stderr, "%s seed %u input %d: %s instead of LoadError: %s\n", target.name, seed, i,
                     typeid(ex).name(), ex.what());
        _exit(1);
      }
    }
    _exit(0);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return "";
  if (WIFEXITED(status)) return std::string(target.name) + ": a contract violation (see stderr), seed " + std::to_string(seed);
  if (WIFSIGNALED(status) && WTERMSIG(status) == SIGALRM)
    return std::string(target.name) + ": hang (more than " + std::to_string(alarm_s) + " s), seed " + std::to_string(seed);
  return std::string(target.name) + ": crash (signal " + std::to_string(WTERMSIG(status)) + "), seed " + std::to_string(seed);
}

TEST(Fuzz, LoadersNeverCrashHangOrAcceptNonsense) {
  const std::string src = RCLRC_SOURCE_DIR;
  const Model panda = Model::panda();
  const int N = computeBaseParameters(panda).m + 3 * panda.dof();
  auto checkModel = [](const Model& m, const char* what) {
    const std::string p = modelProblem(m);
    if (!p.empty()) {
      std::fprintf(stderr, "%s accepted a model with %s\n", what, p.c_str());
      _exit(1);
    }
  };
  const std::vector<Target> targets = {
      {"models/panda.yaml", readAll(src + "/models/panda.yaml"),
       [&](const std::string& t) { checkModel(parseDhYaml(t, "fuzz.yaml"), "parseDhYaml"); }},
      {"tests/data/panda.urdf", readAll(src + "/tests/data/panda.urdf"),
       [&](const std::string& t) { checkModel(parseUrdf(t, "panda_link0", "panda_link8", "fuzz.urdf"), "parseUrdf"); }},
      {"controller config",
       "controller: rclrc\ndt: 0.001\nalpha: 5\ntau_d: 30\nLambda: 10\nGamma: 0.2\nkappa: 1\n"
       "K_c: [20, 20, 20, 20, 8, 8, 5]\nlambda_d: 50\nsigma: 0\naccept_min_speed: 0.05\nblock_steps: 100\n"
       "check_every: 10\nselection_margin: 0\nspread_steps: 4\niterations_per_step: 2\nmax_iterations: 50\n"
       "update: semi_implicit\nbase_parameters: rpna\nW0: 0\n",
       [&](const std::string& t) {
         const ControllerConfig c = parseControllerConfig(t, panda, N, "fuzz.yaml");
         c.validate(panda.dof(), N);  // an accepted config is a valid one
       }},
      {"joint log", logText(),
       [&](const std::string& t) {
         const std::string p = logProblem(parseJointLog(t, "fuzz.csv"));
         if (!p.empty()) {
           std::fprintf(stderr, "parseJointLog accepted a log with %s\n", p.c_str());
           _exit(1);
         }
       }},
  };
  ASSERT_FALSE(targets[0].seed_text.empty());
  ASSERT_FALSE(targets[1].seed_text.empty());
  const int batches = 10, per_batch = 500;  // 5000 inputs per loader
  for (const Target& t : targets)
    for (int b = 0; b < batches; ++b) {
      const std::string problem = runBatch(t, 1000u + static_cast<unsigned>(b), per_batch, 30);
      EXPECT_EQ(problem, "") << problem;
    }
}

}  // namespace
}  // namespace rclrc
