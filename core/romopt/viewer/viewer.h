#pragma once
// The result viewer: one self-contained HTML page (three.js inlined) that draws a robot's motions
// in 3-D with their overlays, a time slider, play / pause and speed (docs/viewer.md).
//
// The page needs no URDF parser: every frame carries the world transform of every body, computed
// here by the toolkit's forward kinematics, and the robot is drawn as capsules along each body's
// links (its origin to its children's joints and to its foot contact points), sized from the
// kinematic tree and the body masses. The page's data is one JSON object in a
// <script type="application/json" id="romopt-scene"> element (read_page_data() reads it back).
//
//   viewer::Scene s;
//   s.terrain = terrain.to_json();
//   s.motions.push_back(viewer::Motion{.name = "LIP", .t = t, .q = q});
//   viewer::write_viewer(out.path("viewer.html"), *robot, s);
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace romopt::robot {
class Robot;
}
namespace romopt::trajopt {
class WalkingProblem;
}
namespace romopt::control {
class Path;
}

namespace romopt::viewer {

/// One drawn motion: configurations at increasing times, and the overlays it has.
struct Motion {
  std::string name;                ///< e.g. "LIP", "ROM"
  std::vector<double> t;           ///< s, increasing
  std::vector<Eigen::VectorXd> q;  ///< configuration per frame (the robot's q)
  /// The ROM's y drawn as a world point per frame (empty: none), beside the CoM. A NaN point:
  /// none at that frame (null in the page's data, the marker hidden), as for swing_target.
  std::vector<Eigen::Vector3d> rom_y;
  struct Force {
    Eigen::Vector3d point, force;  ///< world, N
  };
  std::vector<std::vector<Force>> forces;  ///< per frame (empty: none)
  struct Footstep {
    double t = 0;
    std::string foot;
    Eigen::Vector3d position = Eigen::Vector3d::Zero();
  };
  std::vector<Footstep> footsteps;
  std::vector<Eigen::Vector3d> swing_target;  ///< per frame (empty: none)
  nlohmann::json info = nlohmann::json::object();  ///< shown beside the name (cost, status, ...)
};

struct Scene {
  std::string title;
  nlohmann::json terrain = {{"flat", 0.0}};  ///< terrain::Terrain::to_json() form
  std::vector<Eigen::Vector2d> path;         ///< a path drawn on the ground (empty: none)
  std::vector<Motion> motions;
};

/// The page's data: the robot's skeleton and, per motion, its frames (t, q, CoM, each body's
/// position and quaternion from forward kinematics) and overlays. InputError when a motion's
/// configurations do not fit the robot or its times do not increase.
nlohmann::json scene_json(const robot::Robot& robot, const Scene& scene);
/// One motion's part of that data (e.g. made in a worker process and joined later).
nlohmann::json motion_data(const robot::Robot& robot, const Motion& motion);
/// A scene's data from motions' data (motion_data()); `scene`'s own motions are ignored.
nlohmann::json scene_data(const robot::Robot& robot, const Scene& scene, const nlohmann::json& motions);

/// The HTML page for `data` (scene_json(), or several merged by merge_pages()); three.js inlined
/// from `three_js` (its text) or, when empty, loaded from the relative URL `three_src`.
std::string page_html(const nlohmann::json& data, const std::string& three_js,
                      const std::string& three_src = "three.min.js");

/// The text of three.min.js: $ROMOPT_THREE_JS, else the file the build found (Debian's
/// libjs-three). nullopt, with the reason in `why`, when it cannot be read.
std::optional<std::string> three_js(std::string* why = nullptr);

/// Where a page gets three.js: inlined (`src` empty), else from the relative URL `src`; when that is
/// "three.min.js", write_viewer copies the library beside the page once.
struct ThreeJs {
  std::string src;
};
/// Writes the page to `path` atomically. Returns false (a warning on stderr, nothing written)
/// when three.js is missing.
bool write_viewer(const std::string& path, const robot::Robot& robot, const Scene& scene, const ThreeJs& three = {});
/// The same for data already made (e.g. merged pages).
bool write_viewer_data(const std::string& path, const nlohmann::json& data, const ThreeJs& three = {});

/// The data of a page written by write_viewer (InputError naming `where` when it has none).
nlohmann::json read_page_data(const std::string& html, const std::string& where);
/// The pages' motions in one scene (each motion's name prefixed with its label when the labels
/// are not empty); the first page's terrain, path and robot. InputError when the robots differ.
nlohmann::json merge_pages(const std::vector<nlohmann::json>& pages, const std::vector<std::string>& labels);

/// A solved stride as a motion: the knots' configurations, the CoM, the ROM's y beside the
/// stance foot (when the problem has a ROM whose y is the LIP's CoM-relative-to-foot form),
/// the stance contact forces, the two footsteps and the swing foot's target (its landing point).
Motion stride_motion(const trajopt::WalkingProblem& problem, const Eigen::VectorXd& x, const std::string& name);

/// The ground a stride walks on (the plane through its stance foot), in terrain::Terrain's JSON form.
nlohmann::json stride_terrain(const trajopt::WalkingProblem& problem);

/// Points along a path every `ds` m (and its end).
std::vector<Eigen::Vector2d> sample_path(const control::Path& path, double ds = 0.05);

}  // namespace romopt::viewer
