// URDF loader (urdfdom): the serial chain from link `root` down to link `tip`.
//
// Rules (also in loaders.hpp):
// - Frame 0 is the root link frame; frame i is the child link frame of the i-th moving joint on the path.
//   X_tree_i = (fixed joint origins since frame i-1) * (origin of joint i); the axis is the URDF <axis>.
// - Every body rigidly attached to a moving link through fixed joints (on the path or hanging off it, also
//   below `tip`) is merged into that link. Bodies fixed to the root are part of the fixed base and ignored;
//   side branches that start with a moving joint are not part of the chain and are ignored.
// - The fixed tail from the last moving joint down to `tip` becomes Model::X_flange.
// - A link without <inertial> (or with mass and inertia all zero) is massless; any other <inertial> must be
//   physically valid. The chain as a whole, and the last moving link, must carry mass.
// - Limits: <limit lower upper> when lower < upper (lower == upper, e.g. both omitted, means unlimited;
//   continuous joints are unlimited), velocity and effort when > 0 (0 or absent means unlimited, negative is
//   an error), qdd_max = inf. <dynamics damping friction> (>= 0) -> viscous and Coulomb friction.
// - Hostile input: size and XML depth checked before urdfdom parses; urdfdom's logged errors are errors; the
//   walks are iterative with visited sets (cycles are errors); the built model passes validateModel.
#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <unordered_set>

#include "rclrc/model/loaders.hpp"

namespace rclrc {
namespace {

/// Pose of a child frame in its parent: x_parent = R x_child + p.
struct Pose {
  Mat3 R = Mat3::Identity();
  Vec3 p = Vec3::Zero();
  Pose operator*(const Pose& o) const { return {R * o.R, p + R * o.p}; }
};

Pose toPose(const urdf::Pose& u) {
  // urdfdom stores rpy as a quaternion; R = Rz(yaw) Ry(pitch) Rx(roll).
  const Eigen::Quaterniond quat(u.rotation.w, u.rotation.x, u.rotation.y, u.rotation.z);
  return {quat.normalized().toRotationMatrix(), Vec3(u.position.x, u.position.y, u.position.z)};
}

/// Collects urdfdom's error log while alive (urdfdom reports parse failures only through console_bridge).
class ErrorCapture : public console_bridge::OutputHandler {
 public:
  ErrorCapture() { console_bridge::useOutputHandler(this); }
  ~ErrorCapture() override { console_bridge::restorePreviousOutputHandler(); }
  ErrorCapture(const ErrorCapture&) = delete;
  ErrorCapture& operator=(const ErrorCapture&) = delete;
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level < console_bridge::CONSOLE_BRIDGE_LOG_ERROR) return;
    if (!text_.empty()) text_ += "; ";
    text_ += text;
  }
  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

class UrdfReader {
 public:
  explicit UrdfReader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& element, const std::string& reason) const {
    throw LoadError(source_ + ": " + element + ": " + reason);
  }

  /// The link's own inertial in the link frame (mass 0 when absent).
  RigidBodyInertia linkBody(const urdf::Link& link) const {
    RigidBodyInertia body;
    if (!link.inertial) return body;
    const urdf::Inertial& in = *link.inertial;
    Eigen::Matrix<double, 6, 1> e;
    e << in.ixx, in.iyy, in.izz, in.ixy, in.ixz, in.iyz;
    if (in.mass == 0.0 && e.isZero(0.0)) return body;  // placeholder inertial: massless
    RigidBodyInertia own;                              // in the <inertial><origin> frame, about the CoM
    own.mass = in.mass;
    own.inertia_com = RigidBodyInertia::inertiaFromEntries(e);
    std::string why;
    if (!own.isPhysicallyValid(&why)) fail("link '" + link.name + "' <inertial>", why);
    const Pose c = toPose(in.origin);
    return own.transformedTo(c.R, c.p);  // CoM = origin xyz, J = R J_c R^T
  }

  /// The link and everything attached to it by fixed joints, in the link frame. Depth-first with an explicit
  /// stack (a chain of 20 000 fixed links overflowed the call stack when this recursed) and a visited set (a
  /// link reached twice ends the walk with an error instead of looping); each link is looked up by name, so
  /// the walk is linear in the number of links, not quadratic in a link's children.
  RigidBodyInertia rigidSubtree(const urdf::ModelInterface& um, const urdf::Link& top) const {
    struct Item {
      const urdf::Link* link;
      Pose X;  // the link's frame in top's frame
    };
    std::vector<Item> stack{{&top, Pose{}}};
    std::unordered_set<const urdf::Link*> seen{&top};
    RigidBodyInertia body;
    while (!stack.empty()) {
      const Item it = stack.back();
      stack.pop_back();
      body = body + linkBody(*it.link).transformedTo(it.X.R, it.X.p);
      for (const auto& joint : it.link->child_joints) {
        if (joint->type != urdf::Joint::FIXED) continue;
        const urdf::LinkConstSharedPtr child = um.getLink(joint->child_link_name);
        if (!child) continue;
        if (!seen.insert(child.get()).second)
          fail("joint '" + joint->name + "'", "link '" + child->name + "' is reached twice (a cycle of joints)");
        stack.push_back({child.get(), it.X * toPose(joint->parent_to_joint_origin_transform)});
      }
    }
    return body;
  }

 private:
  std::string source_;
};

/// Whether XML elements nest deeper than `limit`, by a scan of the tags (comments, CDATA, declarations and
/// quoted attribute values skipped). Malformed text is left for the parser to reject.
bool xmlDepthExceeds(const std::string& t, int limit) {
  int depth = 0;
  std::size_t i = 0;
  auto skipPast = [&](const char* end, std::size_t from) {
    const std::size_t k = t.find(end, from);
    return k == std::string::npos ? t.size() : k + std::strlen(end);
  };
  while ((i = t.find('<', i)) != std::string::npos) {
    if (t.compare(i, 4, "<!--") == 0) {
      i = skipPast("-->", i + 4);
    } else if (t.compare(i, 9, "<![CDATA[") == 0) {
      i = skipPast("]]>", i + 9);
    } else if (i + 1 < t.size() && (t[i + 1] == '?' || t[i + 1] == '!')) {
      i = skipPast(">", i + 2);
    } else if (i + 1 < t.size() && t[i + 1] == '/') {
      --depth;
      i = skipPast(">", i + 2);
    } else {
      std::size_t j = i + 1;
      char quote = 0;
      for (; j < t.size(); ++j) {
        const char c = t[j];
        if (quote) {
          if (c == quote) quote = 0;
        } else if (c == '"' || c == '\'') {
          quote = c;
        } else if (c == '>') {
          break;
        }
      }
      if (j < t.size() && t[j - 1] != '/' && ++depth > limit) return true;
      i = j;
    }
  }
  return false;
}

std::string someLinkNames(const urdf::ModelInterface& m) {
  std::string list;
  int k = 0;
  for (const auto& [name, link] : m.links_) {
    if (k++ == 6) return list + ", ... (" + std::to_string(m.links_.size()) + " links)";
    list += (list.empty() ? "" : ", ") + ("'" + name + "'");
  }
  return list;
}

/// Names of the links without children in the subtree of `link`.
void collectLeaves(const urdf::Link& link, std::vector<std::string>& out) {
  if (link.child_links.empty()) out.push_back(link.name);
  for (const auto& c : link.child_links) collectLeaves(*c, out);
}

}  // namespace

Model parseUrdf(const std::string& text, const std::string& root_in, const std::string& tip_in,
                const std::string& source) {
  const UrdfReader rd(source);
  // TinyXML (inside urdfdom) recurses once per nesting level: 100 000 nested elements crashed it.
  if (text.size() > static_cast<std::size_t>(kMaxTextFileBytes))
    rd.fail("invalid URDF", "text too large (" + std::to_string(text.size()) + " bytes, the limit is " +
                                std::to_string(kMaxTextFileBytes) + ")");
  if (xmlDepthExceeds(text, kMaxUrdfXmlDepth))
    rd.fail("invalid URDF", "XML elements nested deeper than " + std::to_string(kMaxUrdfXmlDepth) +
                                " levels (refused before parsing)");
  urdf::ModelInterfaceSharedPtr urdf_model;
  {
    ErrorCapture errors;
    try {
      urdf_model = urdf::parseURDF(text);
    } catch (const std::exception& e) {
      rd.fail("invalid URDF", e.what());
    }
    if (!urdf_model)
      rd.fail("invalid URDF", errors.text().empty() ? "urdfdom could not parse it" : errors.text());
    // urdfdom logs some errors and goes on without the element (<mass value="abc"/> drops the whole
    // <inertial>, leaving a massless link): a logged error is an error.
    if (!errors.text().empty()) rd.fail("invalid URDF", errors.text());
  }
  // A joint cycle is a cycle of shared_ptrs in urdfdom's tree (child_links), which would leak (LeakSanitizer):
  // cut the child lists on every way out, errors included. Nothing below needs them after the walks.
  struct CutChildLists {
    urdf::ModelInterface& m;
    ~CutChildLists() {
      for (auto& [name, link] : m.links_) link->child_links.clear();
    }
  } cut{*urdf_model};
  const urdf::ModelInterface& um = *urdf_model;
  // Empty root/tip: the tree's root and its only leaf (a branching tree lists the leaves to choose from).
  const std::string root = root_in.empty() && um.getRoot() ? um.getRoot()->name : root_in;
  std::string tip = tip_in;
  if (tip.empty()) {
    std::vector<std::string> leaves;
    if (const urdf::LinkConstSharedPtr r = um.getLink(root)) collectLeaves(*r, leaves);
    if (leaves.size() != 1) {
      std::string list;
      for (const auto& l : leaves) list += (list.empty() ? "'" : ", '") + l + "'";
      rd.fail("tip link", "the tree below '" + root + "' has " + std::to_string(leaves.size()) +
                              " leaves, choose the tip (candidates: " + list + ")");
    }
    tip = leaves[0];
  }
  const urdf::LinkConstSharedPtr root_link = um.getLink(root), tip_link = um.getLink(tip);
  if (!root_link) rd.fail("root link '" + root + "'", "no such link (links: " + someLinkNames(um) + ")");
  if (!tip_link) rd.fail("tip link '" + tip + "'", "no such link (links: " + someLinkNames(um) + ")");

  // Joints on the path root -> tip.
  // A visited set ends the walk on a cycle (a <parent> pointing at a descendant, which urdfdom accepts when
  // the cycle is apart from its root); it looped forever while the path grew.
  std::vector<urdf::JointConstSharedPtr> path;
  std::unordered_set<const urdf::Link*> on_path;
  for (urdf::LinkConstSharedPtr l = tip_link; l->name != root;) {
    if (!on_path.insert(l.get()).second)
      rd.fail("link '" + l->name + "'", "is its own ancestor (a cycle of joints above tip link '" + tip + "')");
    const urdf::LinkConstSharedPtr parent = l->getParent();
    if (!l->parent_joint || !parent)
      rd.fail("tip link '" + tip + "'", "is not below root link '" + root + "'");
    path.push_back(l->parent_joint);
    l = parent;
  }
  std::reverse(path.begin(), path.end());

  Model model;
  model.name = um.getName();
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> qmin, qmax, qdmax, taumax, fv, fc;
  bool any_limits = false;
  double total_mass = 0.0, last_mass = 0.0;
  Pose acc;  // frame i-1 -> parent link of the next joint (through fixed joints)
  for (const auto& uj : path) {
    const std::string el = "joint '" + uj->name + "'";
    const Pose origin = toPose(uj->parent_to_joint_origin_transform);
    if (uj->type == urdf::Joint::FIXED) {
      acc = acc * origin;
      continue;
    }
    Joint joint;
    joint.name = uj->name;
    switch (uj->type) {
      case urdf::Joint::REVOLUTE:
      case urdf::Joint::CONTINUOUS:
        joint.type = JointType::Revolute;
        break;
      case urdf::Joint::PRISMATIC:
        joint.type = JointType::Prismatic;
        break;
      case urdf::Joint::FLOATING:
        rd.fail(el, "unsupported joint type 'floating' (a serial chain needs 1-DoF joints)");
      case urdf::Joint::PLANAR:
        rd.fail(el, "unsupported joint type 'planar' (a serial chain needs 1-DoF joints)");
      default:
        rd.fail(el, "unknown joint type");
    }
    if (uj->mimic) rd.fail(el, "mimic joints are not supported (joint '" + uj->mimic->joint_name + "')");
    const Vec3 axis(uj->axis.x, uj->axis.y, uj->axis.z);
    if (!(axis.norm() > 1e-9)) rd.fail(el + " <axis>", "zero axis");
    joint.axis = axis.normalized();
    const Pose tree = acc * origin;
    joint.X_tree = Transform::fromPose(tree.R, tree.p);
    acc = Pose{};

    const urdf::LinkConstSharedPtr child = um.getLink(uj->child_link_name);
    const RigidBodyInertia body = rd.rigidSubtree(um, *child);
    joint.W = body.mass > 0.0 ? body.toParameters() : Vec10::Zero();
    total_mass += body.mass;

    double lo = -inf, hi = inf, qd = inf, tau = inf;
    if (const auto& lim = uj->limits) {
      any_limits = true;
      if (std::isnan(lim->lower) || std::isnan(lim->upper)) rd.fail(el + " <limit>", "lower/upper is NaN");
      if (uj->type != urdf::Joint::CONTINUOUS) {
        if (lim->lower > lim->upper)
          rd.fail(el + " <limit>", "lower (" + std::to_string(lim->lower) + ") is above upper (" +
                                       std::to_string(lim->upper) + ")");
        if (lim->lower < lim->upper) lo = lim->lower, hi = lim->upper;
      }
      // 0 (the default) means unlimited; a negative limit is a mistake, not "unlimited".
      for (auto [v, what] : {std::pair{lim->velocity, "velocity"}, {lim->effort, "effort"}})
        if (!(v >= 0.0)) rd.fail(el + " <limit " + what + ">", "must be >= 0, got " + std::to_string(v));
      if (lim->velocity > 0.0) qd = lim->velocity;
      if (lim->effort > 0.0) tau = lim->effort;
    }
    qmin.push_back(lo), qmax.push_back(hi), qdmax.push_back(qd), taumax.push_back(tau);
    const double damping = uj->dynamics ? uj->dynamics->damping : 0.0;
    const double friction = uj->dynamics ? uj->dynamics->friction : 0.0;
    // A negative damping is checked with the limits in validateModel (identified values can be, e.g. the
    // Panda's joint 6).
    if (!std::isfinite(damping)) rd.fail(el + " <dynamics damping>", "must be finite");
    if (!(friction >= 0.0) || !std::isfinite(friction))
      rd.fail(el + " <dynamics friction>", "must be a finite number >= 0, got " + std::to_string(friction));
    fv.push_back(damping);
    fc.push_back(friction);
    last_mass = body.mass;
    model.joints.push_back(joint);
    model.link_names.push_back(uj->child_link_name);
  }
  if (model.joints.empty()) rd.fail("chain '" + root + "' -> '" + tip + "'", "has no moving joint");
  if (!(total_mass > 0.0))
    rd.fail("chain '" + root + "' -> '" + tip + "'", "has no mass (no moving link carries an <inertial>)");
  // Nothing moves with the last joint: M would be singular (M(n, n) = 0).
  if (!(last_mass > 0.0))
    rd.fail("link '" + model.link_names.back() + "'",
            "the last moving link is massless (with everything fixed to it): M would be singular");
  model.X_flange = Transform::fromPose(acc.R, acc.p);

  const int n = model.dof();
  auto vec = [n](const std::vector<double>& v) { return VectorX(Eigen::Map<const VectorX>(v.data(), n)); };
  if (any_limits) model.limits = {vec(qmin), vec(qmax), vec(qdmax), VectorX::Constant(n, inf), vec(taumax)};
  // URDF has no home posture: the point of the limits nearest to zero (the Panda's joint 4 excludes 0).
  model.home = VectorX::Zero(n);
  for (int i = 0; i < n; ++i) model.home[i] = std::clamp(0.0, qmin[i], qmax[i]);
  model.friction.viscous = vec(fv);
  model.friction.coulomb = vec(fc);
  try {
    model.finalize();
  } catch (const std::invalid_argument& e) {
    throw LoadError(source + ": " + e.what());
  }
  validateModel(model, source, [&](int i) { return "joint '" + model.joints[i].name + "'"; });
  return model;
}

Model loadUrdf(const std::string& path, const std::string& root, const std::string& tip) {
  return parseUrdf(readTextFile(path), root, tip, path);
}

}  // namespace rclrc
