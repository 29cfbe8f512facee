#pragma once
// A path-following layer above a walking controller (the paper's §VIII track: "a high-level
// path-following controller that sends commands (such as walking velocity) to the MPC").
//
//   control::Path path = control::Path::from_json(j, "settings/path");
//   control::PathFollower f(path, options);
//   WalkingCommand c = f.update(t, x, y, yaw);   // every follower period, from the pelvis pose
//   f.progress(), f.cross_track(), f.segment_end_times()
//
// The path: from a start point and heading, a chain of segments, each a straight of `length` m or
// an arc turning by `turn` rad (counter-clockwise positive) with `radius` m, with a target speed.
// The follower projects the pelvis onto the path near its last progress, aims at a look-ahead point
// `lookahead` m further along (pure pursuit in heading), turns at gain·(heading error), limited in
// rate and in its rate of change; walks at the smallest target speed of the segments within
// `preview` m ahead, scaled down linearly with the heading error (to `min_speed_fraction` at
// `stop_heading_error`), limited in acceleration and slowed to stop at the path's end; and steps
// sideways against the cross-track error. Every entry stays inside `limits` (walking_command.h).
#include <Eigen/Core>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "romopt/control/walking_command.h"

namespace romopt::control {

struct PathSegment {
  std::string name;
  double length = 0.0;  ///< path length of the segment in xy, m (an arc: radius · |turn|)
  double turn = 0.0;    ///< heading change, rad (0: a straight)
  double speed = 0.5;   ///< target forward speed, m/s
  // derived by Path
  Eigen::Vector2d start = Eigen::Vector2d::Zero();
  double heading = 0.0;  ///< at the start
  double s0 = 0.0;       ///< arc length at the start
  double radius() const { return turn == 0.0 ? 0.0 : length / std::abs(turn); }
};

class Path {
 public:
  Path() = default;
  /// Chains the segments from `start` with `heading`; InputError (naming `where`) for a segment of
  /// non-positive length, a non-finite entry or a negative speed.
  Path(Eigen::Vector2d start, double heading, std::vector<PathSegment> segments, const std::string& where = "path");

  /// {"start": [x, y], "heading": rad, "segments": [{"name": "...", "straight": m, "speed": m/s} or
  /// {"name": ..., "turn": rad, "radius": m, "speed": m/s}, ...]}; segment keys in `extra_keys` are
  /// allowed and ignored (a course's "slope"), other unknown keys are InputErrors.
  static Path from_json(const nlohmann::json& j, const std::string& where,
                        const std::vector<std::string>& extra_keys = {});
  nlohmann::json to_json() const;

  double length() const;
  const std::vector<PathSegment>& segments() const { return segments_; }
  /// The segment holding arc length s (clamped to the path).
  int segment_at(double s) const;
  Eigen::Vector2d point(double s) const;
  double heading(double s) const;
  /// Arc length of the end of segment i.
  double segment_end(int i) const { return segments_[i].s0 + segments_[i].length; }

  struct Projection {
    double s = 0;            ///< arc length of the nearest point
    double cross_track = 0;  ///< signed distance, left of the path positive, m
    double distance = 0;     ///< |cross_track| (or the distance to an end point)
  };
  /// The nearest point of the path within arc lengths [s_min, s_max].
  Projection project(const Eigen::Vector2d& p, double s_min, double s_max) const;

 private:
  Eigen::Vector2d local_point(const PathSegment& g, double u) const;
  std::vector<PathSegment> segments_;
};

struct PathFollowerOptions {
  double period = 0.02;              ///< s between updates (the caller's clock)
  double lookahead = 0.6;            ///< m
  double heading_gain = 2.0;         ///< turning rate per rad of heading error, 1/s
  double turning_acceleration = 4.0; ///< rad/s² limit on the change of the turning-rate command
  double acceleration = 0.5;         ///< m/s² limit on increasing the forward-speed command
  double deceleration = 1.0;         ///< m/s² limit on decreasing it (and the stop at the end)
  double preview = 0.5;              ///< m: slow down for a slower segment this far ahead
  double stop_heading_error = 1.2;   ///< rad of heading error at which the speed is min_speed_fraction
  double min_speed_fraction = 0.2;
  double lateral_gain = 1.0;         ///< lateral velocity per m of cross-track error, 1/s
  double search_back = 0.5, search_ahead = 1.5;  ///< m around the last progress for the projection
  double pelvis_height = 0.0;        ///< m: the pelvis height every command asks for (0: the controller's default)
  CommandLimits limits;
  /// Keys: the field names (all optional; pelvis_height 0 or > 0.3); "limits": {forward_velocity, lateral_velocity,
  /// turning_rate}. InputError naming `where` for unknown keys and bad values.
  static PathFollowerOptions from_json(const nlohmann::json& j, const std::string& where);
};

class PathFollower {
 public:
  PathFollower(Path path, PathFollowerOptions options);

  /// The command for pelvis position (x, y) and heading `yaw` at time t (s). Call every
  /// options().period; the first call starts the limits' memory.
  WalkingCommand update(double t, double x, double y, double yaw);

  const Path& path() const { return path_; }
  const PathFollowerOptions& options() const { return o_; }
  double progress() const { return s_; }              ///< arc length of the last projection, m
  double cross_track() const { return cross_; }       ///< of the last update, m (left +)
  double heading_error() const { return heading_error_; }  ///< of the last update, rad
  int segment() const { return path_.segment_at(s_); }
  bool finished() const { return s_ >= path_.length() - 1e-6; }
  /// Per segment: the first update time at which the progress passed its end (NaN: not yet).
  const std::vector<double>& segment_end_times() const { return end_times_; }

 private:
  Path path_;
  PathFollowerOptions o_;
  double s_ = 0, cross_ = 0, heading_error_ = 0;
  double last_t_ = 0;
  bool started_ = false;
  WalkingCommand last_;
  std::vector<double> end_times_;
};

}  // namespace romopt::control
