// Robot plugin `five_link`: the planar five-link walker with a torso (planar base x, z, pitch;
// hips and knees actuated; point feet at the shin ends). The URDF + spec are embedded.
#include <memory>

#include "five_link_data.h"
#include "romopt/plugin/abi.h"
#include "romopt/plugin/registrar.h"
#include "romopt/robot/robot.h"

namespace {

using romopt::plugin::above;
using romopt::plugin::OptionType;
using romopt::plugin::within;

std::unique_ptr<romopt::robot::Robot> make_five_link(const romopt::plugin::Options& o) {
  romopt::robot::RobotSpec spec = romopt::robot::parse_robot_spec_text(
      romopt_embedded::kFiveLinkSpec, "five_link.spec.json (embedded in the five_link plugin)",
      romopt_embedded::kFiveLinkUrdf, "five_link.urdf (embedded in the five_link plugin)");
  spec.standing.pelvis_height = o.get<double>("hip_height");
  const double limit = o.get<double>("torque_limit");
  for (int i = 0; i < spec.nu; ++i) spec.actuators[i].torque_limit = spec.actuators[i].urdf_torque_limit = limit;
  spec.torque_limit.setConstant(limit);
  return std::make_unique<romopt::robot::SpecRobot>(std::move(spec));
}

void register_five_link(romopt::plugin::Registrar& r) {
  r.add<romopt::robot::Robot>(
      {.description = "Planar five-link walker with a torso: planar base, 4 actuators, point feet",
       .options = {{"hip_height", OptionType::kNumber, 0.95, "hip height of the nominal standing pose (m)",
                    within(0.6, 0.99).note("m; the legs are 1 m")},
                   {"torque_limit", OptionType::kNumber, 100.0, "torque limit of every joint (N·m)", above(0)}},
       .check_options = {},
       .create = make_five_link});
}

}  // namespace

ROMOPT_PLUGIN("five_link", "robot", "1.0.0", register_five_link)
