#pragma once
// The operational-space output of a general ROM: y = r(q) = Θe φe(s(F⁻¹ q)) for the stance side's
// signals (left: as given; right: mirrored, so y is in the ROM's left-support coordinates) in a
// stride frame F = (origin, yaw) — the output the general-ROM planner (hybrid_planner.h) plans.
// J = Θe ∂φe/∂s · ∂s/∂q (tangent columns, so ẏ = J v), J̇v = ÿ at v̇ = 0.
#include <Eigen/Core>
#include <memory>
#include <string>

#include "romopt/control/osc_output.h"
#include "romopt/control/walking_fsm.h"
#include "romopt/rom/rom.h"
#include "romopt/trajopt/embedding_signals.h"

namespace romopt::trajopt {

class RomEmbeddingOutput final : public control::OscOutput {
 public:
  /// InputError when the ROM's embedding does not take the signals' size.
  RomEmbeddingOutput(const robot::Robot& robot, std::shared_ptr<const rom::Rom> rom, control::Side side,
                     std::string name);
  std::string name() const override { return name_; }
  int dim() const override { return rom_->n_y(); }
  void evaluate(const multibody::Model& model, multibody::Data<double>& data, const Eigen::VectorXd& q,
                const Eigen::VectorXd& v, control::OscOutputValue& out) const override;
  /// The stride frame the signals are evaluated in.
  void set_frame(const Eigen::Vector3d& origin, double yaw) {
    origin_ = origin;
    yaw_ = yaw;
  }

 private:
  std::shared_ptr<const rom::Rom> rom_;
  EmbeddingSignals signals_;
  std::string name_;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  double yaw_ = 0.0;
  mutable SignalMotion sm_;
  mutable rom::RomEmbeddingMotion em_;
};

}  // namespace romopt::trajopt
