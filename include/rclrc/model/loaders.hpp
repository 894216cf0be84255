#pragma once
// Model loaders. Every load error throws rclrc::LoadError whose message names the file, the field or element
// (e.g. "joints[1].mass") and the reason.
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "rclrc/model/model.hpp"

namespace rclrc {

class LoadError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Largest file readTextFile accepts [bytes] (64 MiB; tests/data/panda.urdf is 6 kB).
constexpr long long kMaxTextFileBytes = 64LL << 20;

/// The whole text of a file, for the loaders. Only regular files up to kMaxTextFileBytes (a FIFO or a device
/// such as /dev/zero has no usable end); throws LoadError "<path>: cannot open file (reason)", "cannot read
/// file (is a directory | not a regular file | reason)" or "file too large (...)".
std::string readTextFile(const std::string& path);

/// The checks every loader applies to the model it built (a finite file can still give nonsense): finite
/// gravity, link parameters, origins and friction; home within the position limits;
/// M(home) finite and positive definite (cond < 1e12); G(home) finite. Throws LoadError "<source>: <field>:
/// <reason>"; joint_field(i) names joint i as the file does (default "joints[i]").
void validateModel(const Model& model, const std::string& source,
                   const std::function<std::string(int)>& joint_field = {});

/// Modified-DH (Craig) YAML file (schema in docs/notation.md and README).
Model loadDhYaml(const std::string& path);
/// Same schema from a YAML string; `source` names it in error messages.
Model parseDhYaml(const std::string& yaml_text, const std::string& source = "<string>");

/// URDF through urdfdom: the chain from link `root` down to link `tip`. Fixed joints are merged into their
/// parent link; frame i is the child link frame of the i-th moving joint. A fixed tail after the last moving
/// joint becomes the flange. Details:
/// - X_tree_i = fixed joint origins since frame i-1 times the origin of joint i (URDF rpy: Rz(y) Ry(p)
/// Rx(r));
///   the axis is the URDF <axis>, normalized. revolute/continuous -> Revolute, prismatic -> Prismatic;
///   floating, planar and mimic joints on the path are errors (elsewhere they are ignored).
/// - Every body attached to a moving link through fixed joints (on the path or off it, also below `tip`) is
///   merged into it; bodies fixed to `root` form the fixed base and are ignored, as are side branches that
///   start with a moving joint.
/// - A link without <inertial> (or with mass and inertia all zero) is massless; any other <inertial> must
/// pass
///   RigidBodyInertia::isPhysicallyValid; the chain must carry some mass.
/// - Limits from <limit>: lower/upper when lower < upper (equal, e.g. both omitted, = unlimited; continuous
///   joints are unlimited), velocity and effort when > 0 (0 = unlimited, negative = error); qdd_max = +inf.
///   <dynamics damping friction> (each >= 0) -> viscous and Coulomb friction. Gravity keeps the Model default
///   (URDF has none); home = the point of the position limits nearest to 0.
/// - Refused before urdfdom parses them: texts over kMaxTextFileBytes and XML nested deeper than
///   kMaxUrdfXmlDepth. An error urdfdom logs (e.g. <mass value="abc"/>, which it drops) is a LoadError. Joint
///   cycles are errors; the walks are iterative and linear in the number of links. The last moving link must
///   carry mass; then validateModel.
/// Deepest XML element nesting a URDF may have (a URDF needs 5: robot/link/visual/geometry/mesh).
constexpr int kMaxUrdfXmlDepth = 64;
/// An empty `root` is the URDF's root link; an empty `tip` is the tree's only leaf (a tree with several
/// leaves is an error that lists them).
Model loadUrdf(const std::string& path, const std::string& root = "", const std::string& tip = "");
Model parseUrdf(const std::string& urdf_text, const std::string& root = "", const std::string& tip = "",
                const std::string& source = "<string>");

/// Sidecar YAML: what a URDF lacks (schema in README "Robot descriptions"): `urdf` (path relative to the
/// sidecar), `name`, `root`, `tip`, `gravity`, `home`, `friction` {viscous, coulomb, offset,
/// coulomb_smoothing} (each a number or one per joint, over the URDF's <dynamics>), `armature` (reflected
/// rotor inertia per joint [kg m^2]), `limits` {qdd_max} and `controller` (gains for the study, the schema of
/// loadControllerConfig; kept as text in Model::controller_yaml).
Model loadSidecar(const std::string& path);
/// The same from texts; `source` and `urdf_source` name them in messages.
Model parseSidecar(const std::string& yaml_text, const std::string& urdf_text, const std::string& source,
                   const std::string& urdf_source);

/// Built-in robot names: panda, ur5e, iiwa14, gen3.
const std::vector<std::string>& builtinRobotNames();
/// A robot by name or file: a built-in name, FILE.urdf (with FILE.yaml beside it read as its sidecar when it
/// exists), FILE.yaml (a sidecar when it has a `urdf` key, else a modified-DH file).
Model loadRobot(const std::string& name_or_path);

/// MJCF export for MuJoCo (diaginertia + quat, `armature` per joint, no damping or contacts). Friction is not
/// exported.
std::string toMjcf(const Model& model);

}  // namespace rclrc
