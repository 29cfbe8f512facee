// Robot plugin `cassie`: Agility Robotics' Cassie with fixed leaf springs (19 q / 18 v,
// 10 actuators, two achilles loop closures, line feet), or with option springs "free" the same
// robot with its knee and heel springs as sprung joints (23 q / 22 v), a plant for simulation.
// Everything generic is in core/romopt/robot; this file supplies the embedded URDFs + specs and
// the options.
#include <memory>

#include "cassie_data.h"
#include "romopt/plugin/abi.h"
#include "romopt/plugin/registrar.h"
#include "romopt/robot/robot.h"
#include "romopt/robot/symmetrize.h"

namespace {

using romopt::plugin::OptionType;
using romopt::plugin::within;

std::unique_ptr<romopt::robot::Robot> make_cassie(const romopt::plugin::Options& o) {
  const bool free_springs = o.get<std::string>("springs") == "free";
  romopt::robot::RobotSpec spec =
      free_springs ? romopt::robot::parse_robot_spec_text(
                         romopt_embedded::kCassieSpringsSpec, "cassie_springs.spec.json (embedded in the cassie plugin)",
                         romopt_embedded::kCassieSpringsUrdf, "cassie_springs.urdf (embedded in the cassie plugin)")
                   : romopt::robot::parse_robot_spec_text(
                         romopt_embedded::kCassieSpec, "cassie.spec.json (embedded in the cassie plugin)",
                         romopt_embedded::kCassieUrdf, "cassie.urdf (embedded in the cassie plugin)");
  spec.select_torque_limits(o.get<std::string>("torque_limits"));
  spec.standing.pelvis_height = o.get<double>("pelvis_height");
  if (!o.get<bool>("symmetric")) return std::make_unique<romopt::robot::SpecRobot>(std::move(spec));
  auto sym = romopt::robot::symmetrize(spec, romopt::robot::build_model(spec));
  return std::make_unique<romopt::robot::SpecRobot>(std::move(sym.spec), std::move(sym.model));
}

void register_cassie(romopt::plugin::Registrar& r) {
  r.add<romopt::robot::Robot>(
      {.description = "Cassie: floating base, 10 actuators, achilles loop closures, line feet; leaf springs fixed (default) or free",
       .options = {{"torque_limits", OptionType::kString, "urdf",
                    "joint torque limits: \"urdf\" (300 N·m) or \"motor\" (Agility's motor limits × gear: "
                    "112.5 / 195.2 / 45 N·m)",
                    {"urdf", "motor"}},
                   {"springs", OptionType::kString, "fixed",
                    "the leaf springs: \"fixed\" (the model the optimizers and controllers use) or \"free\" (knee "
                    "springs 1500 N·m/rad, heel springs 1250 N·m/rad, rest angle 0: 4 more joints, a plant for "
                    "simulation; the multibody model's dynamics leave the springs to the simulator)",
                    {"fixed", "free"}},
                   {"pelvis_height", OptionType::kNumber, 1.0, "pelvis height of the nominal standing pose (m)",
                    within(0.75, 1.05).note("m; Cassie's legs reach about 1.05 m")},
                   {"symmetric", OptionType::kBool, false,
                    "make the model exactly left/right symmetric (romopt::robot::symmetrize): joint-origin angles "
                    "1.570796 become pi/2, each leg body's inertia is averaged with the other leg's mirror image "
                    "(CoMs move by up to 1.1 mm, tarsus), the pelvis CoM y and Ixy, Iyz become 0; total mass kept. "
                    "false: the reference numbers (mirror holds to ~5e-4 relative in M and h)"}},
       .check_options = {},
       .create = make_cassie});
}

}  // namespace

ROMOPT_PLUGIN("cassie", "robot", "1.0.0", register_cassie)
