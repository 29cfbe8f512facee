#pragma once
// Helpers for the multibody tests: models, random states, central differences.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <random>

#include "romopt/multibody/multibody.h"
#include "test_models.h"

namespace romopt::multibody::test {

struct NamedModel {
  std::string name;
  Model model;
};

inline std::string cassiePath() {
  return std::string(ROMOPT_SOURCE_DIR) + "/plugins/robots/cassie/cassie.urdf";
}
inline bool haveCassie() { return std::filesystem::exists(cassiePath()); }

/// The test models; `damped` keeps URDF damping (else zero), armature set on a few joints.
inline std::vector<NamedModel> testModels(bool damped = true) {
  std::vector<NamedModel> out;
  ModelOptions fixed;
  fixed.base = BaseType::kFixed;
  fixed.read_damping = damped;
  out.push_back({"double_pendulum", Model::fromUrdfString(doublePendulum(0.3), fixed)});
  out.back().model.setArmature("j2", 0.05);
  ModelOptions fl;
  fl.read_damping = damped;
  out.push_back({"floating_chain", Model::fromUrdfString(floatingChain(0.2), fl)});
  out.back().model.setArmature("ja1", 0.02);
  ModelOptions pl;
  pl.base = BaseType::kPlanar;
  out.push_back({"five_link", Model::fromUrdfString(fiveLink(), pl)});
  if (haveCassie()) {
    ModelOptions c;
    c.read_damping = damped;
    out.push_back({"cassie", Model::fromUrdfFile(cassiePath(), c)});
  }
  return out;
}

inline Eigen::VectorXd randomVector(int n, unsigned seed, double scale = 1.0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-scale, scale);
  Eigen::VectorXd x(n);
  for (int i = 0; i < n; ++i) x(i) = u(rng);
  return x;
}

/// Max-abs relative error ‖A − B‖∞ / max(1, ‖B‖∞).
inline double relErr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  EXPECT_EQ(A.rows(), B.rows());
  EXPECT_EQ(A.cols(), B.cols());
  if (A.size() == 0) return 0.0;
  return (A - B).cwiseAbs().maxCoeff() / std::max(1.0, B.cwiseAbs().maxCoeff());
}

/// Central difference of f over the tangent space at q (columns nv): f(q ⊕ ε e_k).
inline Eigen::MatrixXd fdTangent(const Model& model, const Eigen::VectorXd& q,
                                 const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f,
                                 double eps = 1e-6) {
  const Eigen::VectorXd f0 = f(q);
  Eigen::MatrixXd D(f0.size(), model.nv);
  for (int k = 0; k < model.nv; ++k) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(model.nv);
    e(k) = eps;
    const Eigen::VectorXd qp = integrate<double>(model, q, e, 1.0);
    const Eigen::VectorXd qm = integrate<double>(model, q, -e, 1.0);
    D.col(k) = (f(qp) - f(qm)) / (2 * eps);
  }
  return D;
}

/// Central difference over a plain vector.
inline Eigen::MatrixXd fdVector(const Eigen::VectorXd& x,
                                const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f,
                                double eps = 1e-6) {
  const Eigen::VectorXd f0 = f(x);
  Eigen::MatrixXd D(f0.size(), x.size());
  for (int k = 0; k < x.size(); ++k) {
    Eigen::VectorXd xp = x, xm = x;
    xp(k) += eps;
    xm(k) -= eps;
    D.col(k) = (f(xp) - f(xm)) / (2 * eps);
  }
  return D;
}

}  // namespace romopt::multibody::test
