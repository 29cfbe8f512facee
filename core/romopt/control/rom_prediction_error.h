#pragma once
// How well a ROM predicts the closed loop (docs/control.md, "ROM prediction error"): from the
// measured ROM state z = (y, ẏ) at successive planner ticks of one stride (CoM relative to the
// stance foot in its heading frame, ROM coordinates), the measured acceleration
// (ẏ_b − ẏ_a) / (t_b − t_a) against the trapezoidal mean of the ROM's prediction
// ½ (g(z_a) + g(z_b)), and the same for a reference model (the LIP). Pairs that span a stance
// change, lie within `skip` of a stride's start (the impact and the force blend) or are further
// apart than `max_gap` are not used.
//
//   RomPredictionError e(rom_g, RomPredictionError::lip());
//   e.add(t, stride, time_in_stride, z);   // every planner tick
//   e.to_json();                           // {"rom": {"rms": [x, y, z]}, "reference": {...}, "samples": n}
#include <Eigen/Core>
#include <functional>
#include <nlohmann/json.hpp>

namespace romopt::control {

class RomPredictionError {
 public:
  using Dynamics = std::function<Eigen::Vector3d(const Eigen::VectorXd&)>;
  /// `rom`, `reference`: ÿ = g(z) for a 6-vector z. Throws InputError for null functions or
  /// non-positive `max_gap`.
  RomPredictionError(Dynamics rom, Dynamics reference, double skip = 0.03, double max_gap = 0.05);
  /// The 3D LIP's g(z) = (g·y1/y3, g·y2/y3, 0), from rom::LipDynamicsBasis (the LIP of lip_rom()).
  static Dynamics lip();

  /// Adds the measured state at time t (stride index, time since the stride's start). Non-finite
  /// states are ignored (and break the chain of pairs).
  void add(double t, int stride, double time_in_stride, const Eigen::VectorXd& z);

  int samples() const { return n_; }
  /// Root mean square of measured minus predicted acceleration per axis [m/s²].
  Eigen::Vector3d rom_rms() const;
  Eigen::Vector3d reference_rms() const;
  /// Mean of measured minus predicted (the bias) per axis.
  Eigen::Vector3d rom_mean() const;
  Eigen::Vector3d reference_mean() const;
  /// {"samples": n, "rom": {"rms": [..], "mean": [..]}, "reference": {...}}.
  nlohmann::json to_json() const;

 private:
  Dynamics rom_, ref_;
  double skip_, max_gap_;
  bool have_prev_ = false;
  double t_prev_ = 0.0;
  int stride_prev_ = 0;
  Eigen::VectorXd z_prev_;
  Eigen::Vector3d g_prev_ = Eigen::Vector3d::Zero(), r_prev_ = Eigen::Vector3d::Zero();
  int n_ = 0;
  Eigen::Vector3d sum_rom_ = Eigen::Vector3d::Zero(), sq_rom_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum_ref_ = Eigen::Vector3d::Zero(), sq_ref_ = Eigen::Vector3d::Zero();
};

}  // namespace romopt::control
