#pragma once
// Walking tasks (paper §III-E, Table I): one stride (half gait) of given length, pelvis height,
// ground incline, turning rate and duration, and distributions over them.
#include <Eigen/Core>
#include <array>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

namespace romopt::trajopt {

struct Task {
  double stride_length = 0.0;  ///< m, along the ground's uphill direction
  /// m: the base origin's height above the ground at the start of the stride; NaN = free.
  double pelvis_height = std::numeric_limits<double>::quiet_NaN();
  double ground_incline = 0.0;  ///< rad, rising along +x
  double turning_rate = 0.0;    ///< rad/s about the ground normal
  double duration = 0.35;       ///< s, the stride's duration

  bool has_pelvis_height() const { return pelvis_height == pelvis_height; }
  double turning_angle() const { return turning_rate * duration; }

  static constexpr int kNumParameters = 5;
  static const std::array<const char*, kNumParameters>& parameter_names();
  double parameter(int i) const;
  void set_parameter(int i, double value);

  /// "" when `value` may be parameter i (within its physical_range; a pelvis height may also be
  /// NaN, free), else what it must be, e.g. "must be within [-5, 5] m".
  static std::string parameter_issue(int i, double value);

  nlohmann::json to_json() const;
  /// Keys are parameter names; missing keys keep `defaults`. InputError naming `where`.
  static Task from_json(const nlohmann::json& j, const std::string& where, const Task& defaults);
  static Task from_json(const nlohmann::json& j, const std::string& where) { return from_json(j, where, Task{}); }
};

/// A distribution over tasks: each parameter fixed, uniform in [lo, hi], or on a grid.
///   {"stride_length": 0.2}                       fixed
///   {"stride_length": {"uniform": [-0.4, 0.4]}}
///   {"stride_length": {"uniform": [-0.4, 0.4], "cells": 4}}   stratified (below)
///   {"stride_length": {"grid": [0.1, 0.2, 0.3]}}   (values; sample() picks one uniformly)
/// Parameters not given are fixed at `defaults`.
///
/// Stratified sampling (the authors' grid with jitter, FACTS.md "Task grids"): a uniform
/// parameter with `cells` = k splits [lo, hi] into k equal cells; the strata are the
/// combinations of cells over all such parameters (strata() of them), and sample(rng, s) draws
/// uniformly within stratum s. N samples cycling over the strata cover the box evenly, so
/// the mean cost of one iteration is comparable with the next one's (the step rule's shrink
/// test compares them). Each sample is still uniform over the box when s is uniform.
class TaskDistribution {
 public:
  enum class Kind { kFixed, kUniform, kGrid };
  struct Parameter {
    Kind kind = Kind::kFixed;
    double value = 0, lo = 0, hi = 0;
    int cells = 1;  ///< kUniform: equal cells of [lo, hi] for stratified sampling
    std::vector<double> grid;
  };
  static TaskDistribution from_json(const nlohmann::json& j, const std::string& where, const Task& defaults);
  /// A task drawn within stratum `stratum` (0 ≤ stratum < strata()); with no `cells` given
  /// there is one stratum, the whole box.
  Task sample(std::mt19937_64& rng, int stratum = 0) const;
  /// The number of strata: the product of the uniform parameters' `cells` (1 without).
  int strata() const;
  /// The centre task (each parameter's value, box centre or middle grid value).
  Task center() const;
  /// Every combination of grid values (fixed/uniform parameters at their centres).
  std::vector<Task> grid() const;
  const Parameter& parameter(int i) const { return params_[i]; }
  nlohmann::json to_json() const;

 private:
  std::array<Parameter, Task::kNumParameters> params_;
};

}  // namespace romopt::trajopt
