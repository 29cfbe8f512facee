#include "romopt/control/rom_prediction_error.h"

#include <cmath>
#include <memory>

#include "romopt/common/error.h"
#include "romopt/rom/bases.h"

namespace romopt::control {

RomPredictionError::RomPredictionError(Dynamics rom, Dynamics reference, double skip, double max_gap)
    : rom_(std::move(rom)), ref_(std::move(reference)), skip_(skip), max_gap_(max_gap) {
  if (!rom_ || !ref_) throw InputError("rom_prediction_error", "both dynamics functions are needed");
  if (!(max_gap_ > 0.0)) throw InputError("rom_prediction_error", "max_gap must be > 0");
}

RomPredictionError::Dynamics RomPredictionError::lip() {
  auto basis = std::make_shared<const rom::LipDynamicsBasis>(3);
  return [basis](const Eigen::VectorXd& z) {
    Eigen::Vector2d phi;
    basis->eval(z, phi);
    return Eigen::Vector3d(phi[0], phi[1], 0.0);
  };
}

void RomPredictionError::add(double t, int stride, double time_in_stride, const Eigen::VectorXd& z) {
  if (z.size() != 6 || !z.allFinite() || !std::isfinite(t)) {
    have_prev_ = false;
    return;
  }
  const Eigen::Vector3d g = rom_(z), r = ref_(z);
  if (have_prev_ && stride == stride_prev_ && time_in_stride - (t - t_prev_) >= skip_ - 1e-12 && t > t_prev_ &&
      t - t_prev_ <= max_gap_ && g.allFinite() && r.allFinite()) {
    const Eigen::Vector3d a = (z.tail<3>() - z_prev_.tail<3>()) / (t - t_prev_);
    const Eigen::Vector3d e_rom = a - 0.5 * (g + g_prev_), e_ref = a - 0.5 * (r + r_prev_);
    ++n_;
    sum_rom_ += e_rom;
    sq_rom_ += e_rom.cwiseAbs2();
    sum_ref_ += e_ref;
    sq_ref_ += e_ref.cwiseAbs2();
  }
  have_prev_ = g.allFinite() && r.allFinite();
  t_prev_ = t;
  stride_prev_ = stride;
  z_prev_ = z;
  g_prev_ = g;
  r_prev_ = r;
}

Eigen::Vector3d RomPredictionError::rom_rms() const {
  return n_ ? Eigen::Vector3d((sq_rom_ / n_).cwiseSqrt()) : Eigen::Vector3d::Zero();
}
Eigen::Vector3d RomPredictionError::reference_rms() const {
  return n_ ? Eigen::Vector3d((sq_ref_ / n_).cwiseSqrt()) : Eigen::Vector3d::Zero();
}
Eigen::Vector3d RomPredictionError::rom_mean() const { return n_ ? Eigen::Vector3d(sum_rom_ / n_) : Eigen::Vector3d::Zero(); }
Eigen::Vector3d RomPredictionError::reference_mean() const {
  return n_ ? Eigen::Vector3d(sum_ref_ / n_) : Eigen::Vector3d::Zero();
}

nlohmann::json RomPredictionError::to_json() const {
  auto v = [](const Eigen::Vector3d& x) { return nlohmann::json::array({x[0], x[1], x[2]}); };
  return {{"samples", n_},
          {"rom", {{"rms", v(rom_rms())}, {"mean", v(rom_mean())}}},
          {"reference", {{"rms", v(reference_rms())}, {"mean", v(reference_mean())}}}};
}

}  // namespace romopt::control
