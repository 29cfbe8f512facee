#include "romopt/study/standing_study.h"

#include <chrono>
#include <cmath>
#include <iostream>
#include <sstream>

#include "romopt/common/error.h"
#include "romopt/common/physical_range.h"
#include "romopt/io/plot.h"
#include "romopt/io/progress.h"
#include "romopt/multibody/multibody.h"
#include "romopt/robot/robot.h"
#include "romopt/robot/statics.h"

namespace romopt::study {

namespace {

std::vector<double> to_vec(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

nlohmann::json stand_at(const robot::Robot& robot, double height) {
  const auto t0 = std::chrono::steady_clock::now();
  nlohmann::json r{{"pelvis_height", height}};
  Eigen::VectorXd q;
  try {
    q = robot.standing_pose(height);
  } catch (const std::exception& e) {
    r["status"] = "infeasible";
    r["message"] = e.what();
    return r;
  }
  const double ik_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto& model = robot.model();
  const auto& spec = robot.spec();
  multibody::Data<double> data(model);
  multibody::forwardKinematics(model, data, Eigen::VectorXd(q));

  // Feet flat: every contact point of a stance foot on the ground (z = 0).
  std::vector<int> feet = spec.standing.stance_feet;
  if (feet.empty())
    for (int f = 0; f < static_cast<int>(spec.feet.size()); ++f) feet.push_back(f);
  const auto points = spec.contact_points();
  const auto frames = robot.contact_frame_ids();
  double max_foot_z = 0;
  nlohmann::json contact = nlohmann::json::array();
  for (size_t i = 0; i < points.size(); ++i) {
    if (std::find(feet.begin(), feet.end(), points[i].foot) == feet.end()) continue;
    Eigen::Vector3d p = multibody::pointPosition(model, data, frames[i], Eigen::Vector3d(points[i].point));
    max_foot_z = std::max(max_foot_z, std::abs(p.z()));
    contact.push_back({{"point", points[i].name}, {"position", {p.x(), p.y(), p.z()}}});
  }
  double loop_residual = 0;
  const auto loops = robot.loop_closure_constraints();
  if (loops.dim() > 0) {
    multibody::ConstraintData<double> cd(model, loops);
    multibody::computeConstraints(model, data, loops, cd, Eigen::VectorXd(q));
    loop_residual = cd.phi.lpNorm<Eigen::Infinity>();
  }
  const Eigen::Vector3d com = multibody::centerOfMass(model, data);
  const auto st = robot::static_torques(robot, q, feet);

  r["status"] = st.within_limits ? "ok" : "over_limits";
  r["ik_time_s"] = ik_s;
  r["q"] = to_vec(q);
  r["com"] = {com.x(), com.y(), com.z()};
  r["max_foot_height"] = max_foot_z;
  r["loop_closure_residual"] = loop_residual;
  r["contact_points"] = contact;
  r["static_torques"] = to_vec(st.u);
  r["constraint_forces"] = to_vec(st.lambda);
  r["statics_residual"] = st.residual;
  r["max_torque_limit_ratio"] = st.max_limit_ratio;
  r["min_normal_force"] = st.min_normal_force;
  r["within_limits"] = st.within_limits;
  return r;
}

std::vector<double> read_heights(const experiment::Experiment& exp) {
  std::vector<double> heights;
  const auto& hs = exp.settings["pelvis_heights"];
  for (size_t i = 0; i < hs.size(); ++i) {
    const std::string at = exp.file + ":/settings/pelvis_heights/" + std::to_string(i);
    if (!hs[i].is_number()) throw InputError(at, "expected a number of metres, got " + hs[i].dump());
    if (!physical_range::kPelvisHeight.contains(hs[i].get<double>()))
      throw InputError(at, physical_range::kPelvisHeight.describe() + ", got " + hs[i].dump());
    heights.push_back(hs[i].get<double>());
  }
  if (heights.empty()) throw InputError(exp.file + ":/settings/pelvis_heights", "give at least one height");
  return heights;
}

}  // namespace

StudySpec standing_study() {
  using plugin::OptionType;
  StudySpec s;
  s.name = "standing";
  s.description = "standing poses by IK over pelvis heights, with the static torques that hold them";
  s.sections = {{"robot", "robot", true, "the robot to stand"}};
  s.settings = {
      {"pelvis_heights", OptionType::kArray, nlohmann::json::array({0.8, 0.9, 1.0}),
       "pelvis heights above the ground to stand at [m]"},
      {"plot", OptionType::kBool, true, "draw standing.png"},
  };
  s.check = [](const experiment::Experiment& exp) { (void)read_heights(exp); };
  s.run = [](const experiment::Experiment& exp, io::ResultDir& out, const RunContext& ctx) -> int {
    const std::vector<double> heights = read_heights(exp);
    auto robot = exp.create<robot::Robot>("robot");
    const auto& spec = robot->spec();
    io::Progress progress("standing " + spec.name, static_cast<long>(heights.size()), ctx.quiet);
    nlohmann::json poses = nlohmann::json::array();
    std::ostringstream csv;
    csv << "pelvis_height,status,com_x,com_y,com_z,max_foot_height,loop_closure_residual,"
           "max_torque_limit_ratio,min_normal_force";
    for (const auto& a : spec.actuators) csv << ",u_" << a.name;
    csv << "\n";
    int failed = 0;
    for (size_t i = 0; i < heights.size(); ++i) {
      auto r = stand_at(*robot, heights[i]);
      const bool ok = r["status"] != "infeasible";
      failed += !ok;
      csv << heights[i] << "," << r["status"].get<std::string>();
      if (ok) {
        for (int k = 0; k < 3; ++k) csv << "," << r["com"][k].get<double>();
        csv << "," << r["max_foot_height"].get<double>() << "," << r["loop_closure_residual"].get<double>()
            << "," << r["max_torque_limit_ratio"].get<double>() << "," << r["min_normal_force"].get<double>();
        for (const auto& u : r["static_torques"]) csv << "," << u.get<double>();
      }
      csv << "\n";
      progress.update(static_cast<long>(i + 1), "h " + std::to_string(heights[i]) + " m: " +
                                                    r["status"].get<std::string>());
      poses.push_back(std::move(r));
    }
    progress.finish();
    nlohmann::json actuators = nlohmann::json::array();
    for (const auto& a : spec.actuators)
      actuators.push_back({{"name", a.name}, {"torque_limit", a.torque_limit}});
    out.write_json("result.json", {{"schema", "romopt.standing/1"},
                                   {"robot", spec.name},
                                   {"q_names", spec.q_names},
                                   {"actuators", actuators},
                                   {"poses", poses},
                                   {"failed", failed}});
    out.write_text("standing.csv", csv.str());
    if (exp.settings["plot"].get<bool>())
      io::run_plot("standing.py", {out.path("result.json"), out.path("standing.png")});
    if (failed == static_cast<int>(heights.size()))
      throw StudyError("no pelvis height could be stood at (see result.json)");
    return 0;
  };
  return s;
}

}  // namespace romopt::study
