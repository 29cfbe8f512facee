// ns per call of the multibody algorithms on Cassie (plugins/robots/cassie/cassie.urdf, floating
// base, nq 19 / nv 18), over 1000 random states cycled. Compare with FACTS.md's Pinocchio 3
// figures; run with --benchmark_repetitions=3 --benchmark_report_aggregates_only=true.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <iostream>
#include <random>

#include "romopt/multibody/multibody.h"

namespace mb = romopt::multibody;
using Eigen::Vector3d;
using Eigen::VectorXd;

namespace {

/// A Cassie-sized stand-in (pelvis + two 7-body legs) when the Cassie URDF is absent.
std::string generatedUrdf() {
  std::string s = "<robot name=\"gen\"><link name=\"pelvis\"><inertial><mass value=\"10\"/>"
                  "<inertia ixx=\"0.1\" iyy=\"0.1\" izz=\"0.1\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/>"
                  "</inertial></link>";
  for (const char* side : {"left", "right"}) {
    std::string parent = "pelvis";
    for (int k = 0; k < 6; ++k) {
      const std::string name = std::string("l") + std::to_string(k) + "_" + side;
      s += "<link name=\"" + name + "\"><inertial><origin xyz=\"0.02 0.01 -0.1\"/><mass value=\"1\"/>"
           "<inertia ixx=\"0.01\" iyy=\"0.01\" izz=\"0.01\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>"
           "<joint name=\"" + name + "_j\" type=\"revolute\"><parent link=\"" + parent + "\"/><child link=\"" +
           name + "\"/><origin xyz=\"0 0.05 -0.2\" rpy=\"0.1 0.2 0.3\"/><axis xyz=\"0 0 1\"/>"
           "<limit lower=\"-1\" upper=\"1\" effort=\"100\" velocity=\"10\"/></joint>";
      parent = name;
    }
  }
  return s + "</robot>";
}

struct Fixture {
  mb::Model model;
  mb::ConstraintSet contacts;  ///< both toes (front + rear) + both loop closures
  std::vector<VectorXd> q, v, a, tau;
  int toe = 0;
  Vector3d toe_front{-0.0457, 0.112, 0};
  bool cassie = false;

  Fixture() {
    const std::string path = std::string(ROMOPT_SOURCE_DIR) + "/plugins/robots/cassie/cassie.urdf";
    cassie = std::filesystem::exists(path);
    model = cassie ? mb::Model::fromUrdfFile(path) : mb::Model::fromUrdfString(generatedUrdf());
    if (cassie) {
      for (const char* t : {"toe_left", "toe_right"}) {
        const int f = model.frameId(t);
        contacts.contacts.push_back({f, toe_front});
        contacts.contacts.push_back({f, Vector3d(0.088, 0, 0)});
      }
      contacts.distances.push_back({model.frameId("heel_spring_left"), Vector3d(0.11877, -0.01, 0),
                                    model.frameId("thigh_left"), Vector3d(0, 0, 0.045), 0.5012});
      contacts.distances.push_back({model.frameId("heel_spring_right"), Vector3d(0.11877, -0.01, 0),
                                    model.frameId("thigh_right"), Vector3d(0, 0, -0.045), 0.5012});
      toe = model.frameId("toe_left");
    } else {
      toe = model.frameId("l5_left");
      contacts.contacts.push_back({toe, toe_front});
      contacts.contacts.push_back({model.frameId("l5_right"), toe_front});
    }
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int i = 0; i < 1000; ++i) {
      q.push_back(mb::randomConfiguration(model, 1000 + i));
      VectorXd x(model.nv), y(model.nv), z(model.nv);
      for (int k = 0; k < model.nv; ++k) {
        x(k) = u(rng);
        y(k) = u(rng);
        z(k) = 10 * u(rng);
      }
      v.push_back(x);
      a.push_back(y);
      tau.push_back(z);
    }
  }
};

Fixture& fx() {
  static Fixture f;
  return f;
}

#define ROMOPT_BENCH(NAME, BODY)                      \
  void NAME(benchmark::State& st) {                   \
    Fixture& F = fx();                                \
    const mb::Model& M = F.model;                     \
    mb::Data<double> d(M);                            \
    (void)M;                                          \
    std::size_t i = 0;                                \
    for (auto _ : st) {                               \
      const VectorXd& q = F.q[i];                     \
      const VectorXd& v = F.v[i];                     \
      const VectorXd& a = F.a[i];                     \
      const VectorXd& tau = F.tau[i];                 \
      (void)q; (void)v; (void)a; (void)tau;           \
      BODY;                                           \
      i = (i + 1) % F.q.size();                       \
    }                                                 \
  }                                                   \
  BENCHMARK(NAME)

ROMOPT_BENCH(Rnea, benchmark::DoNotOptimize(mb::rnea<double>(M, d, q, v, a).data()));
ROMOPT_BENCH(NonLinearEffects, benchmark::DoNotOptimize(mb::bias<double>(M, d, q, v).data()));
ROMOPT_BENCH(Crba, benchmark::DoNotOptimize(mb::crba<double>(M, d, q).data()));
ROMOPT_BENCH(ForwardDynamics,
             benchmark::DoNotOptimize(mb::forwardDynamics<double>(M, d, q, v, tau).data()));
ROMOPT_BENCH(RneaDerivatives, {
  mb::rneaDerivatives<double>(M, d, q, v, a);
  benchmark::DoNotOptimize(d.dtau_dq.data());
});
ROMOPT_BENCH(ForwardDynamicsDerivatives, {
  mb::forwardDynamicsDerivatives<double>(M, d, q, v, tau);
  benchmark::DoNotOptimize(d.ddq_dq.data());
});
ROMOPT_BENCH(FkPlusContactJacobian, {
  static thread_local Eigen::Matrix3Xd J(3, M.nv);
  mb::forwardKinematics<double>(M, d, q);
  mb::pointJacobian<double>(M, d, F.toe, F.toe_front, J);
  benchmark::DoNotOptimize(J.data());
});
ROMOPT_BENCH(FkPlusFramePlacements, {
  mb::forwardKinematics<double>(M, d, q);
  for (int f = 0; f < static_cast<int>(M.frames.size()); ++f)
    benchmark::DoNotOptimize(mb::framePose<double>(M, d, f).p.data());
});
ROMOPT_BENCH(CenterOfMass, {
  mb::forwardKinematics<double>(M, d, q);
  benchmark::DoNotOptimize(mb::centerOfMass<double>(M, d).data());
});
ROMOPT_BENCH(CenterOfMassJacobian, {
  mb::forwardKinematics<double>(M, d, q);
  benchmark::DoNotOptimize(mb::centerOfMassJacobian<double>(M, d).data());
});

void ConstrainedForwardDynamics(benchmark::State& st) {
  Fixture& F = fx();
  mb::Data<double> d(F.model);
  mb::ConstraintData<double> cd(F.model, F.contacts);
  std::size_t i = 0;
  for (auto _ : st) {
    mb::constrainedForwardDynamics<double>(F.model, d, F.contacts, cd, F.q[i], F.v[i], F.tau[i]);
    benchmark::DoNotOptimize(cd.ddq.data());
    i = (i + 1) % F.q.size();
  }
}
BENCHMARK(ConstrainedForwardDynamics);

void ConstrainedForwardDynamicsDerivatives(benchmark::State& st) {
  Fixture& F = fx();
  mb::Data<double> d(F.model);
  mb::ConstraintData<double> cd(F.model, F.contacts);
  mb::DerivativeWorkspace ws(F.model);
  mb::ConstrainedDynamicsDerivatives out;
  std::size_t i = 0;
  for (auto _ : st) {
    mb::constrainedForwardDynamicsDerivatives(F.model, d, F.contacts, cd, ws, F.q[i], F.v[i],
                                              F.tau[i], out);
    benchmark::DoNotOptimize(out.ddq_dq.data());
    i = (i + 1) % F.q.size();
  }
}
BENCHMARK(ConstrainedForwardDynamicsDerivatives);

void PointDerivativesAD(benchmark::State& st) {
  Fixture& F = fx();
  mb::DerivativeWorkspace ws(F.model);
  mb::PointDerivatives out;
  std::size_t i = 0;
  for (auto _ : st) {
    mb::pointDerivatives(F.model, ws, F.toe, F.toe_front, F.q[i], F.v[i], F.a[i], out);
    benchmark::DoNotOptimize(out.dpddot_dq.data());
    i = (i + 1) % F.q.size();
  }
}
BENCHMARK(PointDerivativesAD);

}  // namespace

int main(int argc, char** argv) {
  std::cout << "model: " << (fx().cassie ? "Cassie (plugins/robots/cassie/cassie.urdf)" : "generated")
            << ", nq " << fx().model.nq << ", nv " << fx().model.nv << ", constraint rows "
            << fx().contacts.dim() << "\n";
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
