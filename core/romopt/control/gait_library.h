#pragma once
// A ROM's own optimal gaits: one stride of trajectory optimization with the ROM embedded (R3) at
// every task of a tensor grid (the `gait_library` study writes them). The planner regularizes
// toward the gait interpolated at the commanded task (paper §IX "MPC for a General ROM": Z_reg
// from the optimal ROM's trajectory-optimization solution; docs/control.md, "Regularization").
//
// A gait is stored as the CoM relative to the stance foot, in the stance foot's heading frame
// (x along the foot, z up), for LEFT support, the ROM's own convention: y, ẏ, ÿ at K knots equally
// spaced over the stride, and where the swing foot lands (x, y) relative to the stance foot.
//
// JSON (schema romopt.gait_library/1):
//   {"schema": "romopt.gait_library/1", "robot": "cassie", "rom": "origin text",
//    "duration": 0.35, "knots": K,
//    "axes": [{"parameter": "stride_length", "values": [0, 0.21, 0.42]}, ...],
//    "gaits": [{"task": {...}, "cost": c, "y": [[x, y, z] × K], "ydot": [...], "yddot": [...],
//               "step": [x, y],
//               "rom": {"y": [[n_y] × K], "ydot": [...], "yddot": [...]},             // optional
//               "touchdown": {"q": [n_q], "v_minus": [n_v], "v_plus": [n_v]}}, ...]}  // optional
//   (row-major over the axes, the last axis fastest).
// The optional parts are what the general-ROM planner (trajopt/hybrid_planner.h) regularizes
// toward: the ROM's own output y = r(q) along the gait (for an embedding other than the CoM it
// differs from the CoM's y), and the full state at the touchdown that ends the stride (q with the
// base in the stance foot's heading frame, origin at the stance foot's centre, left support; v⁻
// and v⁺ before and after the impact, base velocities in base axes).
// Axis parameters: stride_length, turning_rate, ground_incline, pelvis_height (trajopt::Task's
// names); a parameter without an axis is whatever the gaits were solved at.
#include <Eigen/Core>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace romopt::control {

struct Gait {
  double duration = 0.0;
  Eigen::MatrixXd y, ydot, yddot;  ///< 3 × K, knot k at time k·duration/(K−1)
  Eigen::Vector2d step = Eigen::Vector2d::Zero();  ///< swing-foot landing − stance foot (x, y)
  double cost = std::numeric_limits<double>::quiet_NaN();  ///< the trajectory optimization's
  /// The ROM's own output along the gait, n_y × K each (empty: not stored).
  Eigen::MatrixXd rom_y, rom_ydot, rom_yddot;
  /// The full state at the touchdown ending the stride (empty: not stored); see the file comment.
  Eigen::VectorXd q_touchdown, v_minus, v_plus;

  int knots() const { return static_cast<int>(y.cols()); }
  bool has_rom_output() const { return rom_y.size() > 0; }
  bool has_touchdown() const { return q_touchdown.size() > 0; }
  /// rom_y and rom_ydot at phase s, as sample() (asserts has_rom_output()).
  void sample_rom(double s, Eigen::VectorXd& y_out, Eigen::VectorXd& ydot_out) const;
  /// y and ẏ at phase s ∈ [0, 1] (clamped; time s·duration): the cubic Hermite interpolant of
  /// (y, ẏ) and that of (ẏ, ÿ) between knots.
  void sample(double s, Eigen::Vector3d& y_out, Eigen::Vector3d& ydot_out) const;

  nlohmann::json to_json() const;
  /// InputError naming `where` for missing keys, wrong sizes or non-finite values.
  static Gait from_json(const nlohmann::json& j, const std::string& where);
};

/// Where to look a gait up; NaN: the middle of that axis (or nothing, without the axis).
struct GaitQuery {
  double stride_length = std::numeric_limits<double>::quiet_NaN();
  double turning_rate = std::numeric_limits<double>::quiet_NaN();
  double ground_incline = std::numeric_limits<double>::quiet_NaN();
  double pelvis_height = std::numeric_limits<double>::quiet_NaN();
  double value(const std::string& parameter) const;
};

class GaitLibrary {
 public:
  struct Axis {
    std::string parameter;       ///< one of parameters()
    std::vector<double> values;  ///< strictly increasing, at least one
  };
  static const std::vector<std::string>& parameters();

  /// `gaits` row-major over `axes` (the last fastest), all with the same knots and duration.
  /// Throws InputError naming `where` otherwise.
  GaitLibrary(std::vector<Axis> axes, std::vector<Gait> gaits, const std::string& where = "gait_library");

  const std::vector<Axis>& axes() const { return axes_; }
  const std::vector<Gait>& gaits() const { return gaits_; }
  double duration() const { return gaits_.front().duration; }
  int knots() const { return gaits_.front().knots(); }

  /// The gait at `q`: multilinear interpolation of y, ẏ, ÿ and the step over the grid cell
  /// holding the query, each coordinate clamped to its axis (no extrapolation beyond the box
  /// the gaits were solved on). The ROM output and the touchdown state are interpolated the
  /// same way when every gait has them (a floating base's quaternion is then not unit: its user
  /// normalizes it).
  Gait at(const GaitQuery& q) const;

  /// Provenance, free (robot, ROM origin, the solver's settings); kept by to_json.
  nlohmann::json info = nlohmann::json::object();

  nlohmann::json to_json() const;
  /// Reads the schema above; InputError naming `where` (a file name or a JSON pointer).
  static GaitLibrary from_json(const nlohmann::json& j, const std::string& where);
  /// A gait-library file, or a ROM file that carries one under metadata.gait_library.
  static GaitLibrary load(const std::string& path);

 private:
  std::vector<Axis> axes_;
  std::vector<Gait> gaits_;
};

}  // namespace romopt::control
