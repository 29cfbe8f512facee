#pragma once
// Pushes: timed external forces on one body of the robot during a closed-loop run (the
// robustness question of how hard a walking robot can be shoved and keep walking).
//
//   auto pushes = parse_pushes(settings["pushes"], spec, model, "exp.json:/settings/pushes");
//   PushSchedule schedule(pushes, spec, sim.time_step());
//   schedule.update(sim, sim.state(), {});                 // before the first step
//   ... after each step: schedule.update(sim, sim.state(), detector.add(sample));
//
// A push starts at its time `t`, or, with `after_touchdown`, that long after the first touchdown
// (of its `foot`, or of any) at or after `t`: a push at mid-stance of a 0.35 s stance is
// {"after_touchdown": 0.175}. It holds its force over whole simulator steps, those that start in
// [start, start + duration): the impulse it delivers is the force times that many steps.
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "romopt/sim/gait_analysis.h"
#include "romopt/sim/simulator.h"

namespace romopt::sim {

struct Push {
  double t = 0;                  ///< the earliest start, s
  double after_touchdown = -1;   ///< s after the first touchdown at or after t (< 0: start at t)
  int foot = -1;                 ///< the foot whose touchdown counts (RobotSpec::feet; -1: either)
  double duration = 0.1;         ///< s
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  ///< N, in `frame`
  bool heading_frame = false;    ///< force in the pelvis heading frame at the start (x forward, z up)
  int body = 0;                  ///< model body pushed (at its centre of mass; it has mass)
  std::string body_name, foot_name;
};

/// Reads `[{"t": s, "duration": s, "force": [N, N, N] | "impulse": [N·s, N·s, N·s], "frame":
/// "world" | "heading", "body": name, "after_touchdown": s, "foot": name}, ...]` (frame "world",
/// body the model's first with mass (the base's), no after_touchdown by default). InputError
/// naming `at`/i/key: an unknown key, a wrong type, a time not in [0, 1e4] s, a duration not in
/// (0, 1] s, an after_touchdown not in [0, 10] s, a force above 1e5 N, an unknown body or foot
/// (the message lists the known ones), a foot without after_touchdown.
std::vector<Push> parse_pushes(const nlohmann::json& j, const robot::RobotSpec& spec, const multibody::Model& model,
                               const std::string& at);

/// Sets and clears a simulator's external forces as the pushes fall due.
class PushSchedule {
 public:
  /// `spec`: the pushed robot's (a heading frame needs its floating base).
  PushSchedule(std::vector<Push> pushes, const robot::RobotSpec& spec, double time_step);
  /// Call with the state before every step (after the last one): the forces of the steps from
  /// `s.time` on are set on `sim`. `touchdowns`: the footsteps the last step completed.
  void update(Simulator& sim, const SimState& s, const std::vector<Footstep>& touchdowns);
  /// Per push: its settings, and when it started and ended (null when it did not), the force in
  /// the world frame, the steps it acted in and the impulse it delivered.
  nlohmann::json report() const;

 private:
  struct Status {
    double touchdown = -1;  ///< the touchdown it waits for was at this time (< 0: not yet)
    double start = -1, end = -1;
    Eigen::Vector3d world = Eigen::Vector3d::Zero();
    long steps = 0;
  };
  std::vector<Push> pushes_;
  std::vector<Status> status_;
  double dt_;
  bool floating_;
};

}  // namespace romopt::sim
