#pragma once
// The command a walking controller follows, its limits and its checking: bad commands are clamped
// or replaced with a message, never a crash (issue 7).
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace romopt::control {

struct WalkingCommand {
  double forward_velocity = 0.0;  ///< m/s along the pelvis heading
  double lateral_velocity = 0.0;  ///< m/s to the left
  double turning_rate = 0.0;      ///< rad/s (yaw, counter-clockwise)
  /// Pelvis height above the ground [m]; NaN: the controller's default.
  double pelvis_height = std::numeric_limits<double>::quiet_NaN();
};

struct CommandLimits {
  double forward_velocity = 1.5, lateral_velocity = 0.3, turning_rate = 1.0;
  double pelvis_height_min = 0.7, pelvis_height_max = 1.05;
};

struct CommandCheck {
  WalkingCommand applied;             ///< what the controller follows
  std::vector<std::string> messages;  ///< one per clamped or replaced entry
  bool changed() const { return !messages.empty(); }
};

/// Clamps each entry into its limits; a non-finite entry is replaced by the previous command's
/// (`previous`), pelvis_height NaN is kept (the default). Messages say what and why.
CommandCheck check_command(const WalkingCommand& command, const CommandLimits& limits, const WalkingCommand& previous);

/// {"forward_velocity": ..., "lateral_velocity": ..., "turning_rate": ..., "pelvis_height": ...}
/// (all optional; unknown keys, non-numbers and values outside their physical_range are
/// InputErrors naming `where`).
WalkingCommand command_from_json(const nlohmann::json& j, const std::string& where);
nlohmann::json to_json(const WalkingCommand& c);

}  // namespace romopt::control
