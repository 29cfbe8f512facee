#include "romopt/trajopt/rom_embedding_output.h"

#include <algorithm>

#include "romopt/common/error.h"
#include "romopt/trajopt/hybrid_planner_problem.h"

namespace romopt::trajopt {

namespace {

EmbeddingSignals side_signals(const robot::Robot& robot, const rom::Rom& rom, control::Side side) {
  EmbeddingSignals s(robot, rom.embedding_signals, std::max(0, foot_named(robot.spec(), "left")), "rom_embedding_output");
  if (s.size() != rom.n_q())
    throw InputError("rom_embedding_output", "the ROM's embedding takes " + std::to_string(rom.n_q()) +
                                                 " inputs but its signals give " + std::to_string(s.size()));
  if (side == control::Side::kLeft) return s;
  return s.mirrored();
}

}  // namespace

RomEmbeddingOutput::RomEmbeddingOutput(const robot::Robot& robot, std::shared_ptr<const rom::Rom> rom,
                                       control::Side side, std::string name)
    : rom_(std::move(rom)), signals_(side_signals(robot, *rom_, side)), name_(std::move(name)) {}

void RomEmbeddingOutput::evaluate(const multibody::Model& /*model*/, multibody::Data<double>& /*data*/,
                                  const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                  control::OscOutputValue& out) const {
  Eigen::VectorXd qn = q;
  qn.segment<4>(3).normalize();
  // v̇ = 0: the signals' s̈ is J̇_s v, and the embedding's ÿ is then J̇ v
  signals_.motion(configuration_in_frame(qn, origin_, yaw_), v, Eigen::VectorXd::Zero(v.size()), sm_);
  rom_->embed_motion(sm_.s, sm_.sd, sm_.sdd, em_);
  out.y = em_.y;
  out.ydot = em_.ydot;
  out.J = em_.J * sm_.ds_dq;
  out.Jdotv = em_.yddot;
}

}  // namespace romopt::trajopt
