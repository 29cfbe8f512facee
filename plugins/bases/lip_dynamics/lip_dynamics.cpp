// Basis plugin `lip_dynamics`: the LIP's dynamics features of z = (y, ẏ):
// 3D [g·y1/y3, g·y2/y3], 2D [g·y1/y2] (romopt::rom::LipDynamicsBasis).
#include "romopt/plugin/registrar.h"
#include "romopt/rom/bases.h"

namespace {
using romopt::plugin::OptionType;

void register_me(romopt::plugin::Registrar& r) {
  r.add<romopt::rom::Basis>(
      {.description = "LIP dynamics features of (y, ydot): 3D [g*y1/y3, g*y2/y3], 2D [g*y1/y2]",
       .options = {{"dimension", OptionType::kInt, 3, "3 (y = x, y, z; input size 6) or 2 (y = x, z; input size 4)"},
                   {"gravity", OptionType::kNumber, 9.80665, "gravitational acceleration g in m/s^2"}},
       .check_options = nullptr,
       .create = [](const romopt::plugin::Options& o) -> std::unique_ptr<romopt::rom::Basis> {
         return std::make_unique<romopt::rom::LipDynamicsBasis>(o.get<int>("dimension"), o.get<double>("gravity"));
       }});
}
}  // namespace

ROMOPT_PLUGIN("lip_dynamics", "basis", "1.0.0", register_me)
