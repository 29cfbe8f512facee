#pragma once
// Footsteps and periodic gaits from a closed-loop run (paper §VIII, Table III; FACTS.md
// "Periodic-gait criteria"): over a window of 4 consecutive footsteps the stride length varies
// < 2 cm, the side stepping < 3 cm, the pelvis height < 3 cm and the pelvis yaw (its change per
// step, so that turning gaits count) < 0.1 rad. The torque cost of a run is reported over the
// last such window.
#include <Eigen/Core>
#include <optional>
#include <vector>

namespace romopt::sim {

struct GaitSample {
  double t = 0;
  std::vector<bool> foot_contact;            ///< per foot: any of its points in contact
  std::vector<Eigen::Vector3d> foot_position;  ///< per foot: mean of its contact points, world
  double pelvis_height = 0;                  ///< above the ground
  double pelvis_yaw = 0;                     ///< rad, heading of the pelvis x axis
};

struct Footstep {
  double t = 0;
  int foot = -1;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double pelvis_height = 0, pelvis_yaw = 0;
};

/// A foot touches down when it is in contact after at least `min_flight` seconds without.
std::vector<Footstep> detect_footsteps(const std::vector<GaitSample>& samples, double min_flight = 0.05);

/// detect_footsteps one sample at a time, as a run goes (a push timed from a touchdown): the
/// footsteps it returns over a run are those detect_footsteps finds in the run's samples.
class FootstepDetector {
 public:
  explicit FootstepDetector(double min_flight = 0.05) : min_flight_(min_flight) {}
  /// The footsteps that `s` completes (at most one per foot), in foot order.
  std::vector<Footstep> add(const GaitSample& s);

 private:
  double min_flight_;
  bool started_ = false;
  std::vector<double> lift_;  ///< per foot: the time it left the ground; < 0: on the ground
};

struct GaitCriteria {
  int window = 4;               ///< consecutive footsteps
  double stride_length = 0.02;  ///< m, max − min of the step's forward component
  double side_step = 0.03;      ///< m, max − min of |the step's lateral component|
  double pelvis_height = 0.03;  ///< m, max − min at touchdown
  double pelvis_yaw = 0.1;      ///< rad, max − min of the yaw change per step
};

struct PeriodicWindow {
  int first = 0, last = 0;  ///< footstep indices (inclusive)
  double t_begin = 0, t_end = 0;
  double stride_length = 0;  ///< mean forward step, m
  double side_step = 0;      ///< mean |lateral step|, m
};

/// The last window of `criteria.window` consecutive footsteps (alternating feet) meeting the
/// criteria. Steps are measured in the pelvis heading frame at the earlier footstep, and the step
/// criteria compare steps of the same parity (left-to-right with left-to-right): in a turn the
/// outer foot's steps are longer than the inner's by design. The pelvis height compares all.
std::optional<PeriodicWindow> find_periodic_window(const std::vector<Footstep>& steps, const GaitCriteria& criteria);

/// Mean velocity over the last `window` seconds of a recorded base path: forward and lateral in
/// the heading frame (at the middle of each sample step), summed sample by sample (a turning
/// path's chord is shorter than the path),
/// and the turning rate from the summed, wrapped yaw changes (so a total turn beyond ±π counts in
/// full; the samples must be dense enough that one step turns less than π).
struct WindowSpeed {
  double window_s = 0;  ///< the span actually covered (from the first sample in the window)
  double forward_velocity = 0, lateral_velocity = 0, turning_rate = 0;
};
/// Empty when fewer than 2 samples or a zero span. `t`, `position` and `yaw` have equal sizes.
std::optional<WindowSpeed> window_speed(const std::vector<double>& t, const std::vector<Eigen::Vector3d>& position,
                                        const std::vector<double>& yaw, double window);

}  // namespace romopt::sim
