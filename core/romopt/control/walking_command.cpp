#include "romopt/control/walking_command.h"

#include <algorithm>
#include <cmath>

#include "romopt/common/error.h"
#include "romopt/common/physical_range.h"

namespace romopt::control {

namespace {

void clamp_entry(const char* name, double& x, double lo, double hi, double previous, std::vector<std::string>& msgs) {
  if (!std::isfinite(x)) {
    std::string m = name;
    m += " is not a number: kept the previous value ";
    m += std::to_string(previous);
    msgs.push_back(std::move(m));
    x = previous;
    return;
  }
  if (x < lo || x > hi) {
    const double c = std::clamp(x, lo, hi);
    std::string m = name;
    m += " ";
    m += std::to_string(x);
    m += " is beyond the limit [";
    m += std::to_string(lo);
    m += ", ";
    m += std::to_string(hi);
    m += "]: clamped to ";
    m += std::to_string(c);
    msgs.push_back(std::move(m));
    x = c;
  }
}

}  // namespace

CommandCheck check_command(const WalkingCommand& command, const CommandLimits& l, const WalkingCommand& previous) {
  CommandCheck r;
  r.applied = command;
  auto& a = r.applied;
  clamp_entry("forward_velocity", a.forward_velocity, -l.forward_velocity, l.forward_velocity,
              std::isfinite(previous.forward_velocity) ? previous.forward_velocity : 0.0, r.messages);
  clamp_entry("lateral_velocity", a.lateral_velocity, -l.lateral_velocity, l.lateral_velocity,
              std::isfinite(previous.lateral_velocity) ? previous.lateral_velocity : 0.0, r.messages);
  clamp_entry("turning_rate", a.turning_rate, -l.turning_rate, l.turning_rate,
              std::isfinite(previous.turning_rate) ? previous.turning_rate : 0.0, r.messages);
  if (std::isinf(a.pelvis_height)) {
    r.messages.push_back("pelvis_height is infinite: using the controller's default");
    a.pelvis_height = std::numeric_limits<double>::quiet_NaN();
  } else if (std::isfinite(a.pelvis_height)) {
    clamp_entry("pelvis_height", a.pelvis_height, l.pelvis_height_min, l.pelvis_height_max, previous.pelvis_height,
                r.messages);
  }
  return r;
}

WalkingCommand command_from_json(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) throw InputError(where, "a command must be an object");
  WalkingCommand c;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string at = where + "/" + it.key();
    double* dst = nullptr;
    const PhysicalRange* range = nullptr;
    if (it.key() == "forward_velocity") dst = &c.forward_velocity, range = &physical_range::kSpeed;
    else if (it.key() == "lateral_velocity") dst = &c.lateral_velocity, range = &physical_range::kSpeed;
    else if (it.key() == "turning_rate") dst = &c.turning_rate, range = &physical_range::kTurningRate;
    else if (it.key() == "pelvis_height") dst = &c.pelvis_height, range = &physical_range::kPelvisHeight;
    else if (it.key() == "t") continue;
    else
      throw InputError(at, "unknown command entry (known: t, forward_velocity, lateral_velocity, turning_rate, "
                           "pelvis_height)");
    if (!it.value().is_number()) throw InputError(at, "must be a number");
    *dst = it.value().get<double>();
    // a controller clamps a command to its limits; a value beyond any walk is a typo, refused
    if (!range->contains(*dst)) throw InputError(at, range->describe());
  }
  return c;
}

nlohmann::json to_json(const WalkingCommand& c) {
  nlohmann::json j{{"forward_velocity", c.forward_velocity},
                   {"lateral_velocity", c.lateral_velocity},
                   {"turning_rate", c.turning_rate}};
  j["pelvis_height"] = std::isfinite(c.pelvis_height) ? nlohmann::json(c.pelvis_height) : nlohmann::json(nullptr);
  return j;
}

}  // namespace romopt::control
