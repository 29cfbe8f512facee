#include "romopt/optim/qp_solver.h"

namespace romopt::optim {

const char* to_string(QpStatus s) {
  switch (s) {
    case QpStatus::kSolved: return "solved";
    case QpStatus::kInfeasible: return "infeasible";
    case QpStatus::kIterationLimit: return "iteration_limit";
    case QpStatus::kInvalidProblem: return "invalid_problem";
  }
  return "unknown";
}

int QpActiveSet::size() const {
  int k = 0;
  for (QpBound b : in) k += b != QpBound::kInactive;
  for (QpBound b : x) k += b != QpBound::kInactive;
  return k;
}

QpWarmStart QpWarmStart::from(const QpResult& r) {
  QpWarmStart w;
  w.assign(r);
  return w;
}

void QpWarmStart::assign(const QpResult& r) {
  active_set.in.assign(r.active_set.in.begin(), r.active_set.in.end());
  active_set.x.assign(r.active_set.x.begin(), r.active_set.x.end());
  x = r.x;
  lambda_eq = r.lambda_eq;
  lambda_in = r.lambda_in;
  lambda_x = r.lambda_x;
}

}  // namespace romopt::optim
