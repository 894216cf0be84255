// Issue 13 (hardening): each test reproduces a defect found by feeding rclrc bad models, files and arguments.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <algorithm>
#include <chrono>
#include <functional>
#include <string>

#include "rclrc/control/controller.hpp"
#include "rclrc/dynamics/data.hpp"
#include "rclrc/model/loaders.hpp"
#include "test_helpers.hpp"

namespace rclrc {
namespace {

// Expects `f` to throw E whose message contains every string of `parts`.
template <class E, class F>
void expectThrowWith(F&& f, std::initializer_list<std::string> parts) {
  try {
    f();
    ADD_FAILURE() << "no exception";
  } catch (const E& e) {
    for (const std::string& p : parts) EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
  }
}

std::string robot(const std::string& body) { return "<robot name=\"t\">" + body + "</robot>"; }
std::string massLink(const std::string& name, const std::string& mass = "1") {
  return "<link name=\"" + name + "\"><inertial><mass value=\"" + mass +
         "\"/><inertia ixx=\"0.1\" iyy=\"0.1\" izz=\"0.1\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>";
}
std::string joint(const std::string& name, const std::string& type, const std::string& parent,
                  const std::string& child, const std::string& extra = "") {
  return "<joint name=\"" + name + "\" type=\"" + type + "\"><parent link=\"" + parent + "\"/><child link=\"" +
         child + "\"/>" + extra + "</joint>";
}
const std::string kLimit = "<limit lower=\"-1\" upper=\"1\" velocity=\"1\" effort=\"1\"/>";
// Root a, one revolute joint to b (with `extra` inside the joint), plus `more`.
std::string oneJoint(const std::string& extra, const std::string& more = "", const std::string& b = massLink("b")) {
  return robot("<link name=\"a\"/>" + b + joint("j", "revolute", "a", "b", extra) + more);
}
void expectUrdfError(const std::string& urdf, const std::string& tip, std::initializer_list<std::string> parts) {
  expectThrowWith<LoadError>([&] { parseUrdf(urdf, "a", tip, "t.urdf"); }, parts);
}
double secondsOf(const std::function<void()>& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Item 1: a model of another joint count was multiplied by P_p out of bounds (heap overflow at 9 joints).
TEST(Hardening, TrueParametersChecksTheJointCount) {
  const Model panda = Model::panda();
  const int N = computeBaseParameters(panda).m + 3 * panda.dof();
  const AdaptiveController ctrl(panda, ControllerConfig::paperDefaults(panda, N));
  EXPECT_EQ(ctrl.trueParameters(panda).size(), N);
  for (int n : {9, 3})
    expectThrowWith<std::invalid_argument>([&] { ctrl.trueParameters(test::randomChain(n, 5)); },
                                           {"trueParameters", "expected 7 joints, got " + std::to_string(n)});
}

// Item 4: a FIFO blocked the loaders forever and /dev/zero grew until bad_alloc.
TEST(Hardening, ReadTextFileOnlyRegularFilesOfBoundedSize) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("rclrc_hardening_read_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string fifo = (dir / "robot.yaml").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  expectThrowWith<LoadError>([&] { loadDhYaml(fifo); }, {fifo + ": cannot read file (not a regular file)"});
  expectThrowWith<LoadError>([&] { loadUrdf("/dev/zero", "a", "b"); }, {"/dev/zero: ", "not a regular file"});
  expectThrowWith<LoadError>([&] { readTextFile(dir.string()); }, {dir.string() + ": ", "is a directory"});
  expectThrowWith<LoadError>([&] { readTextFile((dir / "missing").string()); },
                             {(dir / "missing").string() + ": cannot open file (No such file or directory)"});
  const std::string big = (dir / "big.urdf").string();
  { std::ofstream{big}; }
  fs::resize_file(big, static_cast<std::uintmax_t>(kMaxTextFileBytes) + 1);  // sparse: no disk used
  expectThrowWith<LoadError>([&] { loadUrdf(big, "a", "b"); }, {big + ": file too large"});
  const std::string ok = (dir / "ok.txt").string();
  { std::ofstream{ok} << "abc"; }
  EXPECT_EQ(readTextFile(ok), "abc");
  fs::remove_all(dir);
}

// Item 3: recursion over 20 000 fixed links overflowed the stack; 20 000 fixed children of one link took 5 s
// (quadratic); a joint cycle looped forever; 100 000 nested elements crashed TinyXML.
TEST(Hardening, UrdfWalksAreIterativeLinearAndEndOnCycles) {
  // A chain of k fixed links below b, or k fixed children of b.
  auto build = [](int k, bool fan) {
    std::string text = "<link name=\"a\"/>" + massLink("b") + joint("j", "revolute", "a", "b", kLimit);
    for (int i = 0; i < k; ++i) {
      // std::string(...).append: GCC 12 warns -Wrestrict (falsely) on "f" + std::to_string(i).
      const std::string parent = fan || i == 0 ? "b" : std::string("f").append(std::to_string(i - 1));
      const std::string child = std::string("f").append(std::to_string(i));
      text += massLink(child, "0.001") + joint(std::string("x").append(std::to_string(i)), "fixed", parent, child);
    }
    return robot(text);
  };
  auto loadTime = [&](int k, bool fan) {  // the faster of two loads: less noise from a busy machine
    const std::string text = build(k, fan);
    double best = 1e300;
    for (int rep = 0; rep < 2; ++rep) {
      Model m;
      best = std::min(best, secondsOf([&] { m = parseUrdf(text, "a", "b", "t.urdf"); }));
      EXPECT_EQ(m.dof(), 1);
      EXPECT_NEAR(m.joints[0].W[0], 1.0 + 0.001 * k, 1e-9);  // every fixed link merged into b
    }
    return best;
  };
  for (bool fan : {false, true}) {
    const double small = loadTime(5000, fan), large = loadTime(20000, fan);
    // 4x the links: ~4x the time when linear, 16x when quadratic (the fan took 5 s at 20 000).
    EXPECT_LT(large, 10.0 * small + 0.05) << (fan ? "fan" : "chain") << ": " << small << " s -> " << large << " s";
  }
  // b -> c -> b: urdfdom accepts a cycle apart from its root a; the walk up from the tip looped.
  const std::string cycle = "<link name=\"a\"/>" + massLink("b") + massLink("c") + massLink("d") +
                            joint("j", "revolute", "a", "d", kLimit) + joint("p", "fixed", "b", "c") +
                            joint("q", "fixed", "c", "b");
  expectUrdfError(robot(cycle), "b", {"t.urdf: link '", "cycle of joints"});
  std::string deep = "<robot name=\"t\">";
  for (int i = 0; i < 100000; ++i) deep += "<e>";
  expectUrdfError(deep, "b", {"t.urdf: invalid URDF: XML elements nested deeper than 64 levels"});
  // Comments, quoted '>' and self-closing tags do not count as nesting.
  EXPECT_NO_THROW(parseUrdf("<?xml version=\"1.0\"?><!-- <a><b><c> -->" +
                                oneJoint(kLimit + "<origin xyz=\"0 0 0\" rpy=\"0 0 0\"/>"), "a", "b"));
}

// Item 10: urdfdom logs a bad number and drops the element; limits and friction of the wrong sign; a
// massless last link (M singular).
TEST(Hardening, UrdfLoggedErrorsAndBadValuesAreErrors) {
  expectUrdfError(oneJoint(kLimit, "", "<link name=\"b\"><inertial><mass value=\"abc\"/><inertia ixx=\"0.1\" "
                                       "iyy=\"0.1\" izz=\"0.1\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>"),
                  "b", {"t.urdf: invalid URDF: ", "abc"});
  expectUrdfError(oneJoint("<limit lower=\"-1\" upper=\"1\" velocity=\"-2\" effort=\"1\"/>"), "b",
                  {"t.urdf: joint 'j' <limit velocity>: must be >= 0, got -2"});
  expectUrdfError(oneJoint("<limit lower=\"-1\" upper=\"1\" velocity=\"1\" effort=\"-5\"/>"), "b",
                  {"t.urdf: joint 'j' <limit effort>: must be >= 0, got -5"});
  // Negative damping beyond the Coulomb term at the velocity limit (1 rad/s) would push the joint.
  expectUrdfError(oneJoint(kLimit + "<dynamics damping=\"-0.1\"/>"), "b",
                  {"t.urdf: joint 'j': viscous friction -0.100000 < 0 makes friction push"});
  EXPECT_NO_THROW(parseUrdf(oneJoint(kLimit + "<dynamics damping=\"-0.1\" friction=\"0.2\"/>"), "a", "b"));
  expectUrdfError(oneJoint(kLimit + "<dynamics friction=\"-1\"/>"), "b",
                  {"t.urdf: joint 'j' <dynamics friction>: must be a finite number >= 0"});
  const std::string two = "<link name=\"a\"/>" + massLink("b") + "<link name=\"c\"/>" +
                          joint("j", "revolute", "a", "b", kLimit) + joint("k", "revolute", "b", "c", kLimit);
  expectUrdfError(robot(two), "c", {"t.urdf: link 'c': the last moving link is massless"});
  // Home is the point of the limits nearest 0, so it is inside them.
  const Model m = parseUrdf(oneJoint("<limit lower=\"0.5\" upper=\"1\" velocity=\"1\" effort=\"1\"/>"), "a", "b");
  EXPECT_EQ(m.home[0], 0.5);
}

// Item 9: finite numbers that build a nonsense model were accepted, and reproduce ran on NaN.
TEST(Hardening, DhModelsAreValidatedAfterBuilding) {
  const std::string j0 = "{a: 0, alpha: 0, d: 0.3, mass: 2, com: [0, 0, 0.1], inertia: [0.1, 0.1, 0.1, 0, 0, 0]";
  const std::string j1 = "{a: 0.5, alpha: 1.5707963, d: 0, mass: 1, com: [0.1, 0, 0], inertia: [0.1, 0.1, 0.1, 0, 0, 0]";
  auto doc = [&](const std::string& first, const std::string& second, const std::string& extra = "") {
    return "joints:\n  - " + first + "}\n  - " + second + "}\n" + extra;
  };
  EXPECT_NO_THROW(parseDhYaml(doc(j0, j1), "r.yaml"));
  auto expectDh = [&](const std::string& text, std::initializer_list<std::string> parts) {
    expectThrowWith<LoadError>([&] { parseDhYaml(text, "r.yaml"); }, parts);
  };
  std::string big = j1;
  big.replace(big.find("com: [0.1"), 9, "com: [1e200");
  expectDh(doc(j0, big), {"r.yaml: joints[1]: inertial parameters overflow"});
  std::string heavy = j1;
  heavy.replace(heavy.find("mass: 1"), 7, "mass: 1e308");
  expectDh(doc(j0, heavy), {"r.yaml: ", "overflow"});
  std::string far = j1;
  far.replace(far.find("a: 0.5"), 6, "a: 1e300");
  expectDh(doc(j0, far), {"r.yaml: M(home): not finite"});
  expectDh(doc(j0, j1, "gravity: [0, 0, -1e308]\n"), {"r.yaml: G(home): not finite"});
  expectDh(doc(j0, j1, "home: [2, 0]\n").replace(doc(j0, j1).find("}\n"), 2, ", limits: {q_min: -1, q_max: 1}}\n"),
           {"r.yaml: home[0]: 2.000000 is outside the limits of joints[0] [-1.000000, 1.000000]"});
  // A last link of 1e-300 kg passes the per-link checks, but M(home) is singular to working precision.
  const std::string speck = "{a: 0, alpha: 0, d: 0, mass: 1e-300, com: [0, 0, 0], inertia: [1e-300, 1e-300, "
                            "1e-300, 0, 0, 0]";
  expectDh(doc(j0, speck), {"r.yaml: M(home): not positive definite"});
  expectDh(doc(j0, j1.substr(0, j1.size()) + ", friction: {coulomb: -1}"),
           {"r.yaml: joints[1]: Coulomb friction must be >= 0, got -1"});
}

// Items 10 and 14: a second YAML document was ignored, duplicate config keys kept the first value, non-scalar
// strings gave yaml-cpp's "bad conversion" without file or field, and a huge window a bare std::bad_alloc.
TEST(Hardening, ControllerConfigErrorsNameFileAndField) {
  const Model panda = Model::panda();
  const int N = computeBaseParameters(panda).m + 3 * panda.dof();
  auto expectCfg = [&](const std::string& yaml, std::initializer_list<std::string> parts) {
    expectThrowWith<LoadError>([&] { parseControllerConfig(yaml, panda, N, "c.yaml"); }, parts);
  };
  expectCfg("alpha: 5\n---\nalpha: 6\n", {"c.yaml: document: a second YAML document"});
  expectCfg("alpha: 5\nalpha: 6\n", {"c.yaml: alpha: duplicate key"});
  expectCfg("controller: [rclrc]\n", {"c.yaml: controller: expected a string"});
  expectCfg("update: {a: 1}\n", {"c.yaml: update: expected a string"});
  expectCfg("base_parameters: [qr]\n", {"c.yaml: base_parameters: expected a string"});
  expectCfg("[1, 2]: 3\n", {"c.yaml: document: keys must be plain names"});
  expectCfg("dt: 1.0e-7\n", {"c.yaml: tau_d: the excitation window", "GiB"});
  expectCfg("tau_d: 1.0e5\n", {"c.yaml: tau_d: the excitation window", "GiB"});
  EXPECT_EQ(parseControllerConfig("alpha: 4\n", panda, N, "c.yaml").alpha, 4.0);
  // The model loader too: a second document is not silently dropped.
  expectThrowWith<LoadError>([] { parseDhYaml("name: x\n---\nname: y\n", "m.yaml"); },
                             {"m.yaml: document: a second YAML document"});
}

// Item 5: LLT(n) left ComputationInfo uninitialized and copying Data read it (UBSan: invalid enum load).
TEST(Hardening, DataIsCopyableFromConstruction) {
  const Model panda = Model::panda();
  Data a(panda);
  EXPECT_EQ(a.M_llt.info(), Eigen::Success);
  const Data b = a;
  Data c = std::move(a);
  EXPECT_EQ(b.M_llt.info(), Eigen::Success);
  EXPECT_EQ(c.M_llt.info(), Eigen::Success);
}

}  // namespace
}  // namespace rclrc
