#pragma once
// The LIP as a ROM (paper Eq. 14), in the bases of the paper's Table I: the embedding features
// are the CoM relative to the stance foot plus monomials of the other signals, the dynamics
// features the LIP's (g·y1/y3, g·y2/y3) plus monomials of (y, ẏ); Θ picks the LIP terms so that
// the ROM is exactly the LIP: y = CoM − foot, ÿ = (g y1/y3, g y2/y3, 0) (3D) or
// y = (x, z), ÿ = (g y1/y2, 0) (planar robots).
#include <nlohmann/json.hpp>
#include <string>

#include "romopt/rom/rom.h"
#include "romopt/robot/robot.h"

namespace romopt::trajopt {

struct LipRomConfig {
  /// Highest monomial order of the extra embedding features (of base_height and the joints for
  /// a floating base, of q for a planar one); 0: the LIP's features only.
  int embedding_order = 2;
  /// Highest monomial order of the extra dynamics features (of y, ẏ); 0: the LIP's only.
  int dynamics_order = 2;
  rom::Trainable trainable = rom::Trainable::kBoth;
  /// From {"embedding_order": 2, "dynamics_order": 2, "trainable": "both" | "dynamics_only"}
  /// (missing keys: the defaults); InputError naming `where` + the key's pointer.
  static LipRomConfig from_json(const nlohmann::json& j, const std::string& where);
};

/// The LIP ROM for `robot` (bases created through the plugin registry: monomial, lip_dynamics,
/// composite). Its embedding_signals are EmbeddingSignals::paper_signals(robot).
rom::Rom lip_rom(const robot::Robot& robot, const LipRomConfig& config = {});

}  // namespace romopt::trajopt
