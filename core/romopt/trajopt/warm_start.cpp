#include "romopt/trajopt/warm_start.h"

#include "romopt/common/error.h"
#include "romopt/io/json_values.h"
#include "romopt/multibody/model.h"
#include "romopt/trajopt/nominal_gait.h"

namespace romopt::trajopt {

Eigen::VectorXd knot_configurations(const WalkingProblem& p, const Eigen::VectorXd& x) {
  const auto& knots = p.layout().knots;
  const int nq = p.robot().model().nq;
  Eigen::VectorXd q(static_cast<Eigen::Index>(knots.size()) * nq);
  for (size_t k = 0; k < knots.size(); ++k) q.segment(static_cast<Eigen::Index>(k) * nq, nq) = knots[k].q.of(x);
  return q;
}

void NominalGait::build() {
  if (built_) return;
  built_ = true;
  try {
    x_ = nominal_gait(p_);
    q_ = knot_configurations(p_, x_);
  } catch (const StudyError&) {
    failed_ = true;
  }
}

const Eigen::VectorXd& NominalGait::x() {
  build();
  if (failed_) x_ = nominal_gait(p_);  // throws again, with the IK's message
  return x_;
}

const Eigen::VectorXd& NominalGait::configurations() {
  build();
  return q_;
}

Eigen::VectorXd nominal_configurations(const WalkingProblem& p) { return NominalGait(p).configurations(); }

WarmStart WarmStart::of(const Task& task, const optim::NlpResult& r, const Eigen::VectorXd& nominal_q) {
  return {task, r.x, r.lambda_g, r.lambda_x, nominal_q};
}

nlohmann::json WarmStart::to_json() const {
  return {{"task", task.to_json()},
          {"x", io::vector_to_json(x)},
          {"lambda_g", io::vector_to_json(lambda_g)},
          {"lambda_x", io::vector_to_json(lambda_x)},
          {"nominal_q", io::vector_to_json(nominal_q)}};
}

WarmStart WarmStart::from_json(const nlohmann::json& j, const std::string& where) {
  WarmStart w;
  w.task = Task::from_json(j.at("task"), where + "/task");
  w.x = io::vector_from_json(j.at("x"));
  w.lambda_g = io::vector_from_json(j.at("lambda_g"));
  w.lambda_x = io::vector_from_json(j.at("lambda_x"));
  if (j.contains("nominal_q")) w.nominal_q = io::vector_from_json(j.at("nominal_q"));
  return w;
}

optim::NlpStart WarmStart::start_for(const WalkingProblem& problem, const Eigen::VectorXd& nominal_to) const {
  if (!fits(problem))
    throw InputError("warm start of task " + task.to_json().dump() + ": " + std::to_string(x.size()) +
                     " variables, the problem of task " + problem.task().to_json().dump() + " has " +
                     std::to_string(problem.num_variables()));
  optim::NlpStart s(x);
  s.lambda_g = lambda_g;
  s.lambda_x = lambda_x;
  const auto& model = problem.robot().model();
  const auto& knots = problem.layout().knots;
  const Eigen::Index size = static_cast<Eigen::Index>(knots.size()) * model.nq;
  if (nominal_q.size() != size || nominal_to.size() != size) return s;
  // the base orientation's coordinates [rot_at, rot_at + rot_size): kept
  using multibody::BaseType;
  const bool floating = model.base == BaseType::kFloating, planar = model.base == BaseType::kPlanar;
  const int rot_at = floating ? 3 : planar ? 2 : 0;
  const int rot_size = floating ? 4 : planar ? 1 : 0;
  for (size_t k = 0; k < knots.size(); ++k) {
    const Eigen::Index at = static_cast<Eigen::Index>(k) * model.nq;
    auto q = s.x0.segment(knots[k].q.offset, model.nq);
    const Eigen::VectorXd d = nominal_to.segment(at, model.nq) - nominal_q.segment(at, model.nq);
    q.head(rot_at) += d.head(rot_at);
    q.tail(model.nq - rot_at - rot_size) += d.tail(model.nq - rot_at - rot_size);
  }
  return s;
}

}  // namespace romopt::trajopt
