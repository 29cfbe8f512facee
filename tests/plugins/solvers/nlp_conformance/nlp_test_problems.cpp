#include "nlp_test_problems.h"

#include <cassert>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <stdexcept>

namespace romopt::optim::testing {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
constexpr double kInf = kNlpInfinity;
using PC = ProblemClass;

VectorXd V(std::initializer_list<double> v) {
  VectorXd r(static_cast<int>(v.size()));
  int i = 0;
  for (double d : v) r[i++] = d;
  return r;
}
VectorXd Fill(int n, double v) { return VectorXd::Constant(n, v); }

TestProblem hs006() {
  TestProblem p;
  p.name = "hs006";
  p.source = "Hock-Schittkowski #6: x*=(1,1), f*=0; grad f(x*)=0 so lambda=0";
  p.classes = {PC::kEqualities};
  p.n = 2, p.m = 1;
  p.x_lb = Fill(2, -kInf), p.x_ub = Fill(2, kInf), p.g_lb = V({0}), p.g_ub = V({0});
  p.x0 = V({-1.2, 1.0});
  p.f = [](const VectorXd& x) { return (1 - x[0]) * (1 - x[0]); };
  p.grad = [](const VectorXd& x) { return V({-2 * (1 - x[0]), 0.0}); };
  p.g = [](const VectorXd& x) { return V({10 * (x[1] - x[0] * x[0])}); };
  p.jac = [](const VectorXd& x) {
    MatrixXd J(1, 2);
    J << -20 * x[0], 10;
    return J;
  };
  p.hess = [](const VectorXd&, double s, const VectorXd& l) {
    MatrixXd H = MatrixXd::Zero(2, 2);
    H(0, 0) = 2 * s - 20 * l[0];
    return H;
  };
  p.x_star = V({1, 1}), p.f_star = 0, p.lambda_g_star = V({0}), p.lambda_x_star = V({0, 0});
  return p;
}

TestProblem hs007() {
  TestProblem p;
  p.name = "hs007";
  p.source = "Hock-Schittkowski #7: x*=(0,sqrt(3)), f*=-sqrt(3); lambda=1/(2 sqrt(3)) by hand";
  p.classes = {PC::kEqualities};
  p.n = 2, p.m = 1;
  p.x_lb = Fill(2, -kInf), p.x_ub = Fill(2, kInf), p.g_lb = V({0}), p.g_ub = V({0});
  p.x0 = V({2, 2});
  p.f = [](const VectorXd& x) { return std::log(1 + x[0] * x[0]) - x[1]; };
  p.grad = [](const VectorXd& x) { return V({2 * x[0] / (1 + x[0] * x[0]), -1.0}); };
  p.g = [](const VectorXd& x) {
    const double a = 1 + x[0] * x[0];
    return V({a * a + x[1] * x[1] - 4});
  };
  p.jac = [](const VectorXd& x) {
    MatrixXd J(1, 2);
    J << 4 * x[0] * (1 + x[0] * x[0]), 2 * x[1];
    return J;
  };
  p.hess = [](const VectorXd& x, double s, const VectorXd& l) {
    const double a = 1 + x[0] * x[0];
    MatrixXd H = MatrixXd::Zero(2, 2);
    H(0, 0) = s * (2 - 2 * x[0] * x[0]) / (a * a) + l[0] * (4 + 12 * x[0] * x[0]);
    H(1, 1) = l[0] * 2;
    return H;
  };
  p.x_star = V({0, std::sqrt(3.0)}), p.f_star = -std::sqrt(3.0);
  p.lambda_g_star = V({1 / (2 * std::sqrt(3.0))}), p.lambda_x_star = V({0, 0});
  return p;
}

TestProblem hs021() {
  TestProblem p;
  p.name = "hs021";
  p.source = "Hock-Schittkowski #21: x*=(2,0), f*=-99.96; active lower bound x1=2, z=0.04";
  p.classes = {PC::kBounds, PC::kInequalities};
  p.n = 2, p.m = 1;
  p.x_lb = V({2, -50}), p.x_ub = V({50, 50}), p.g_lb = V({10}), p.g_ub = V({kInf});
  p.x0 = V({-1, -1});
  p.f = [](const VectorXd& x) { return 0.01 * x[0] * x[0] + x[1] * x[1] - 100; };
  p.grad = [](const VectorXd& x) { return V({0.02 * x[0], 2 * x[1]}); };
  p.g = [](const VectorXd& x) { return V({10 * x[0] - x[1]}); };
  p.jac = [](const VectorXd&) {
    MatrixXd J(1, 2);
    J << 10, -1;
    return J;
  };
  p.hess = [](const VectorXd&, double s, const VectorXd&) {
    MatrixXd H = MatrixXd::Zero(2, 2);
    H(0, 0) = 0.02 * s;
    H(1, 1) = 2 * s;
    return H;
  };
  p.x_star = V({2, 0}), p.f_star = -99.96, p.lambda_g_star = V({0}),
  p.lambda_x_star = V({-0.04, 0});
  return p;
}

TestProblem hs035() {
  TestProblem p;
  p.name = "hs035";
  p.source = "Hock-Schittkowski #35 (Beale): x*=(4/3,7/9,4/9), f*=1/9; lambda=2/9 by hand";
  p.classes = {PC::kBounds, PC::kInequalities};
  p.n = 3, p.m = 1;
  p.x_lb = Fill(3, 0), p.x_ub = Fill(3, kInf), p.g_lb = V({-kInf}), p.g_ub = V({3});
  p.x0 = V({0.5, 0.5, 0.5});
  p.f = [](const VectorXd& x) {
    return 9 - 8 * x[0] - 6 * x[1] - 4 * x[2] + 2 * x[0] * x[0] + 2 * x[1] * x[1] +
           x[2] * x[2] + 2 * x[0] * x[1] + 2 * x[0] * x[2];
  };
  p.grad = [](const VectorXd& x) {
    return V({4 * x[0] + 2 * x[1] + 2 * x[2] - 8, 2 * x[0] + 4 * x[1] - 6, 2 * x[0] + 2 * x[2] - 4});
  };
  p.g = [](const VectorXd& x) { return V({x[0] + x[1] + 2 * x[2]}); };
  p.jac = [](const VectorXd&) {
    MatrixXd J(1, 3);
    J << 1, 1, 2;
    return J;
  };
  p.hess = [](const VectorXd&, double s, const VectorXd&) {
    MatrixXd H(3, 3);
    H << 4, 2, 2, 2, 4, 0, 2, 0, 2;
    return MatrixXd(s * H);
  };
  p.x_star = V({4.0 / 3, 7.0 / 9, 4.0 / 9}), p.f_star = 1.0 / 9;
  p.lambda_g_star = V({2.0 / 9}), p.lambda_x_star = V({0, 0, 0});
  return p;
}

TestProblem hs039() {
  TestProblem p;
  p.name = "hs039";
  p.source = "Hock-Schittkowski #39: x*=(1,1,0,0), f*=-1; lambda=(-1,-1) by hand";
  p.classes = {PC::kEqualities};
  p.n = 4, p.m = 2;
  p.x_lb = Fill(4, -kInf), p.x_ub = Fill(4, kInf), p.g_lb = V({0, 0}), p.g_ub = V({0, 0});
  p.x0 = V({2, 2, 2, 2});
  p.f = [](const VectorXd& x) { return -x[0]; };
  p.grad = [](const VectorXd&) { return V({-1, 0, 0, 0}); };
  p.g = [](const VectorXd& x) {
    return V({x[1] - x[0] * x[0] * x[0] - x[2] * x[2], x[0] * x[0] - x[1] - x[3] * x[3]});
  };
  p.jac = [](const VectorXd& x) {
    MatrixXd J(2, 4);
    J << -3 * x[0] * x[0], 1, -2 * x[2], 0, 2 * x[0], -1, 0, -2 * x[3];
    return J;
  };
  p.hess = [](const VectorXd& x, double, const VectorXd& l) {
    MatrixXd H = MatrixXd::Zero(4, 4);
    H(0, 0) = -6 * x[0] * l[0] + 2 * l[1];
    H(2, 2) = -2 * l[0];
    H(3, 3) = -2 * l[1];
    return H;
  };
  p.x_star = V({1, 1, 0, 0}), p.f_star = -1, p.lambda_g_star = V({-1, -1}),
  p.lambda_x_star = V({0, 0, 0, 0});
  return p;
}

TestProblem hs040() {
  TestProblem p;
  p.name = "hs040";
  p.source =
      "Hock-Schittkowski #40: x*=(2^-1/3, 2^-1/2, 2^-11/12, 2^-1/4), f*=-0.25; "
      "lambda=(1/2, -2^(11/12)/4, sqrt(2)/4) by hand";
  p.classes = {PC::kEqualities};
  p.n = 4, p.m = 3;
  p.x_lb = Fill(4, -kInf), p.x_ub = Fill(4, kInf), p.g_lb = Fill(3, 0), p.g_ub = Fill(3, 0);
  p.x0 = V({0.8, 0.8, 0.8, 0.8});
  p.f = [](const VectorXd& x) { return -x.prod(); };
  p.grad = [](const VectorXd& x) {
    VectorXd gr(4);
    for (int i = 0; i < 4; ++i) {
      double pr = 1;
      for (int j = 0; j < 4; ++j)
        if (j != i) pr *= x[j];
      gr[i] = -pr;
    }
    return gr;
  };
  p.g = [](const VectorXd& x) {
    return V({x[0] * x[0] * x[0] + x[1] * x[1] - 1, x[0] * x[0] * x[3] - x[2], x[3] * x[3] - x[1]});
  };
  p.jac = [](const VectorXd& x) {
    MatrixXd J(3, 4);
    J << 3 * x[0] * x[0], 2 * x[1], 0, 0,  //
        2 * x[0] * x[3], 0, -1, x[0] * x[0],  //
        0, -1, 0, 2 * x[3];
    return J;
  };
  p.hess = [](const VectorXd& x, double s, const VectorXd& l) {
    MatrixXd H = MatrixXd::Zero(4, 4);
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) {
        if (i == j) continue;
        double pr = 1;
        for (int k = 0; k < 4; ++k)
          if (k != i && k != j) pr *= x[k];
        H(i, j) = -s * pr;
      }
    H(0, 0) += l[0] * 6 * x[0];
    H(1, 1) += l[0] * 2;
    H(0, 0) += l[1] * 2 * x[3];
    H(3, 0) += l[1] * 2 * x[0];
    H(0, 3) += l[1] * 2 * x[0];
    H(3, 3) += l[2] * 2;
    return H;
  };
  p.x_star = V({std::pow(2.0, -1.0 / 3), std::pow(2.0, -0.5), std::pow(2.0, -11.0 / 12),
                std::pow(2.0, -0.25)});
  p.f_star = -0.25;
  p.lambda_g_star = V({0.5, -0.25 * std::pow(2.0, 11.0 / 12), std::sqrt(2.0) / 4});
  p.lambda_x_star = V({0, 0, 0, 0});
  return p;
}

TestProblem hs048() {
  TestProblem p;
  p.name = "hs048";
  p.source = "Hock-Schittkowski #48 (equality-constrained QP): x*=(1,1,1,1,1), f*=0, lambda=0";
  p.classes = {PC::kEqualities};
  p.n = 5, p.m = 2;
  p.x_lb = Fill(5, -kInf), p.x_ub = Fill(5, kInf), p.g_lb = V({5, -3}), p.g_ub = V({5, -3});
  p.x0 = V({3, 5, -3, 2, -2});
  p.f = [](const VectorXd& x) {
    return (x[0] - 1) * (x[0] - 1) + (x[1] - x[2]) * (x[1] - x[2]) + (x[3] - x[4]) * (x[3] - x[4]);
  };
  p.grad = [](const VectorXd& x) {
    return V({2 * (x[0] - 1), 2 * (x[1] - x[2]), -2 * (x[1] - x[2]), 2 * (x[3] - x[4]),
              -2 * (x[3] - x[4])});
  };
  p.g = [](const VectorXd& x) { return V({x.sum(), x[2] - 2 * (x[3] + x[4])}); };
  p.jac = [](const VectorXd&) {
    MatrixXd J(2, 5);
    J << 1, 1, 1, 1, 1, 0, 0, 1, -2, -2;
    return J;
  };
  p.hess = [](const VectorXd&, double s, const VectorXd&) {
    MatrixXd H = MatrixXd::Zero(5, 5);
    H(0, 0) = 2;
    H(1, 1) = 2, H(2, 2) = 2, H(1, 2) = H(2, 1) = -2;
    H(3, 3) = 2, H(4, 4) = 2, H(3, 4) = H(4, 3) = -2;
    return MatrixXd(s * H);
  };
  p.x_star = Fill(5, 1), p.f_star = 0, p.lambda_g_star = V({0, 0}), p.lambda_x_star = Fill(5, 0);
  return p;
}

TestProblem hs071() {
  TestProblem p;
  p.name = "hs071";
  p.source =
      "Hock-Schittkowski #71 (Ipopt's example): f*=17.0140173; x*, lambda from the KKT system "
      "(Newton on the active-set KKT equations, residual 2e-15)";
  p.classes = {PC::kBounds, PC::kEqualities, PC::kInequalities};
  p.n = 4, p.m = 2;
  p.x_lb = Fill(4, 1), p.x_ub = Fill(4, 5), p.g_lb = V({25, 40}), p.g_ub = V({kInf, 40});
  p.x0 = V({1, 5, 5, 1});
  p.f = [](const VectorXd& x) { return x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2]; };
  p.grad = [](const VectorXd& x) {
    return V({x[0] * x[3] + x[3] * (x[0] + x[1] + x[2]), x[0] * x[3], x[0] * x[3] + 1,
              x[0] * (x[0] + x[1] + x[2])});
  };
  p.g = [](const VectorXd& x) { return V({x.prod(), x.squaredNorm()}); };
  p.jac = [](const VectorXd& x) {
    MatrixXd J(2, 4);
    J << x[1] * x[2] * x[3], x[0] * x[2] * x[3], x[0] * x[1] * x[3], x[0] * x[1] * x[2],  //
        2 * x[0], 2 * x[1], 2 * x[2], 2 * x[3];
    return J;
  };
  p.hess = [](const VectorXd& x, double s, const VectorXd& l) {
    MatrixXd H = MatrixXd::Zero(4, 4);
    H(0, 0) = s * 2 * x[3];
    H(1, 0) = s * x[3];
    H(2, 0) = s * x[3];
    H(3, 0) = s * (2 * x[0] + x[1] + x[2]);
    H(3, 1) = s * x[0];
    H(3, 2) = s * x[0];
    H(1, 0) += l[0] * x[2] * x[3];
    H(2, 0) += l[0] * x[1] * x[3];
    H(2, 1) += l[0] * x[0] * x[3];
    H(3, 0) += l[0] * x[1] * x[2];
    H(3, 1) += l[0] * x[0] * x[2];
    H(3, 2) += l[0] * x[0] * x[1];
    for (int i = 0; i < 4; ++i) H(i, i) += l[1] * 2;
    return MatrixXd(H.selfadjointView<Eigen::Lower>());
  };
  p.x_star = V({1.0, 4.7429996372644165, 3.8211499841848742, 1.3794082931726726});
  p.f_star = 17.014017289156303;
  p.lambda_g_star = V({-0.55229366012072689, 0.16146856677050589});
  p.lambda_x_star = V({-1.0878712286669419, 0, 0, 0});
  return p;
}

TestProblem hs076() {
  TestProblem p;
  p.name = "hs076";
  p.source =
      "Hock-Schittkowski #76: x*=(3/11,23/11,0,6/11), f*=-4.6818181...; lambda_g=(5/11,0,0), "
      "z(x3)=-19/11 by hand";
  p.classes = {PC::kBounds, PC::kInequalities};
  p.n = 4, p.m = 3;
  p.x_lb = Fill(4, 0), p.x_ub = Fill(4, kInf), p.g_lb = V({-kInf, -kInf, 1.5}),
  p.g_ub = V({5, 4, kInf});
  p.x0 = V({0.5, 0.5, 0.5, 0.5});
  static const MatrixXd H = (MatrixXd(4, 4) << 2, 0, -1, 0, 0, 1, 0, 0, -1, 0, 2, 1, 0, 0, 1, 1)
                                .finished();
  static const VectorXd c = V({-1, -3, 1, -1});
  static const MatrixXd A = (MatrixXd(3, 4) << 1, 2, 1, 1, 3, 1, 2, -1, 0, 1, 4, 0).finished();
  p.f = [](const VectorXd& x) { return 0.5 * x.dot(H * x) + c.dot(x); };
  p.grad = [](const VectorXd& x) { return VectorXd(H * x + c); };
  p.g = [](const VectorXd& x) { return VectorXd(A * x); };
  p.jac = [](const VectorXd&) { return A; };
  p.hess = [](const VectorXd&, double s, const VectorXd&) { return MatrixXd(s * H); };
  p.x_star = V({3.0 / 11, 23.0 / 11, 0, 6.0 / 11}), p.f_star = -566.5 / 121;
  p.lambda_g_star = V({5.0 / 11, 0, 0}), p.lambda_x_star = V({0, 0, -19.0 / 11, 0});
  return p;
}

double rosen(const VectorXd& x) {
  return (1 - x[0]) * (1 - x[0]) + 100 * (x[1] - x[0] * x[0]) * (x[1] - x[0] * x[0]);
}
VectorXd rosen_grad(const VectorXd& x) {
  return V({-2 * (1 - x[0]) - 400 * x[0] * (x[1] - x[0] * x[0]), 200 * (x[1] - x[0] * x[0])});
}
MatrixXd rosen_hess(const VectorXd& x) {
  MatrixXd H(2, 2);
  H << 2 - 400 * x[1] + 1200 * x[0] * x[0], -400 * x[0], -400 * x[0], 200;
  return H;
}

TestProblem rosenbrock_disk() {
  TestProblem p;
  p.name = "rosenbrock_disk";
  p.source =
      "Rosenbrock on the unit disk x1^2+x2^2<=1: x*=(0.786415,0.617698), f*=0.045674 "
      "(e.g. MATLAB fmincon docs); x*, lambda by Newton on the KKT equations (residual 3e-14)";
  p.classes = {PC::kInequalities};
  p.n = 2, p.m = 1;
  p.x_lb = Fill(2, -kInf), p.x_ub = Fill(2, kInf), p.g_lb = V({-kInf}), p.g_ub = V({1});
  p.x0 = V({0, 0});
  p.f = rosen;
  p.grad = rosen_grad;
  p.g = [](const VectorXd& x) { return V({x.squaredNorm()}); };
  p.jac = [](const VectorXd& x) {
    MatrixXd J(1, 2);
    J << 2 * x[0], 2 * x[1];
    return J;
  };
  p.hess = [](const VectorXd& x, double s, const VectorXd& l) {
    return MatrixXd(s * rosen_hess(x) + 2 * l[0] * MatrixXd::Identity(2, 2));
  };
  p.x_star = V({0.78641515416842789, 0.61769831252339347});
  p.f_star = 0.045674808719500221;
  p.lambda_g_star = V({0.12149655699928837});
  p.lambda_x_star = V({0, 0});
  return p;
}

TestProblem rosenbrock_bound() {
  TestProblem p;
  p.name = "rosenbrock_bound";
  p.source = "Rosenbrock with x1<=0.5: x*=(0.5,0.25), f*=0.25, z_U(x1)=1 by hand";
  p.classes = {PC::kBounds};
  p.n = 2, p.m = 0;
  p.x_lb = Fill(2, -kInf), p.x_ub = V({0.5, kInf}), p.g_lb = VectorXd(0), p.g_ub = VectorXd(0);
  p.x0 = V({-1.2, 1});
  p.f = rosen;
  p.grad = rosen_grad;
  p.g = [](const VectorXd&) { return VectorXd(0); };
  p.jac = [](const VectorXd&) { return MatrixXd(0, 2); };
  p.hess = [](const VectorXd& x, double s, const VectorXd&) { return MatrixXd(s * rosen_hess(x)); };
  p.x_star = V({0.5, 0.25}), p.f_star = 0.25, p.lambda_g_star = VectorXd(0),
  p.lambda_x_star = V({1, 0});
  return p;
}

TestProblem eq_qp() {
  TestProblem p;
  p.name = "eq_qp";
  p.source =
      "min 1/2 x'diag(1,2,3)x + (1,1,1)'x s.t. x1+x2+x3=1, x1-x2=0: x*=(0.4,0.4,0.2), f*=1.3, "
      "lambda=(-1.6,0.2) from the KKT system";
  p.classes = {PC::kEqualities};
  p.n = 3, p.m = 2;
  p.x_lb = Fill(3, -kInf), p.x_ub = Fill(3, kInf), p.g_lb = V({1, 0}), p.g_ub = V({1, 0});
  p.x0 = V({0, 0, 0});
  static const MatrixXd A = (MatrixXd(2, 3) << 1, 1, 1, 1, -1, 0).finished();
  p.f = [](const VectorXd& x) {
    return 0.5 * (x[0] * x[0] + 2 * x[1] * x[1] + 3 * x[2] * x[2]) + x.sum();
  };
  p.grad = [](const VectorXd& x) { return V({x[0] + 1, 2 * x[1] + 1, 3 * x[2] + 1}); };
  p.g = [](const VectorXd& x) { return VectorXd(A * x); };
  p.jac = [](const VectorXd&) { return A; };
  p.hess = [](const VectorXd&, double s, const VectorXd&) {
    return MatrixXd(s * V({1, 2, 3}).asDiagonal());
  };
  p.x_star = V({0.4, 0.4, 0.2}), p.f_star = 1.3, p.lambda_g_star = V({-1.6, 0.2}),
  p.lambda_x_star = V({0, 0, 0});
  return p;
}

TestProblem degenerate() {
  TestProblem p;
  p.name = "degenerate";
  p.source =
      "min (x1-1)^2+(x2-1)^2 s.t. x1+x2<=2, x1<=1: x*=(1,1); the row and the bound are both "
      "weakly active (zero multipliers, no strict complementarity)";
  p.classes = {PC::kBounds, PC::kInequalities, PC::kDegenerate};
  p.n = 2, p.m = 1;
  p.x_lb = Fill(2, -kInf), p.x_ub = V({1, kInf}), p.g_lb = V({-kInf}), p.g_ub = V({2});
  p.x0 = V({0, 0});
  p.f = [](const VectorXd& x) { return (x.array() - 1).square().sum(); };
  p.grad = [](const VectorXd& x) { return VectorXd(2 * (x.array() - 1)); };
  p.g = [](const VectorXd& x) { return V({x.sum()}); };
  p.jac = [](const VectorXd&) { return MatrixXd::Ones(1, 2); };
  p.hess = [](const VectorXd&, double s, const VectorXd&) {
    return MatrixXd(2 * s * MatrixXd::Identity(2, 2));
  };
  p.x_star = V({1, 1}), p.f_star = 0, p.lambda_g_star = V({0}), p.lambda_x_star = V({0, 0});
  return p;
}

TestProblem infeasible() {
  TestProblem p;
  p.name = "infeasible";
  p.source = "x1+x2>=3 and x1^2+x2^2<=1 have no common point";
  p.classes = {PC::kInequalities, PC::kInfeasible};
  p.n = 2, p.m = 2;
  p.x_lb = Fill(2, -kInf), p.x_ub = Fill(2, kInf), p.g_lb = V({3, -kInf}), p.g_ub = V({kInf, 1});
  p.x0 = V({0.5, 0.5});
  p.f = [](const VectorXd& x) { return x.squaredNorm(); };
  p.grad = [](const VectorXd& x) { return VectorXd(2 * x); };
  p.g = [](const VectorXd& x) { return V({x.sum(), x.squaredNorm()}); };
  p.jac = [](const VectorXd& x) {
    MatrixXd J(2, 2);
    J << 1, 1, 2 * x[0], 2 * x[1];
    return J;
  };
  p.hess = [](const VectorXd&, double s, const VectorXd& l) {
    return MatrixXd((2 * s + 2 * l[1]) * MatrixXd::Identity(2, 2));
  };
  p.expect = Expect::kInfeasible;
  return p;
}

TestProblem failing(const TestProblem& base, NlpEvaluation e) {
  TestProblem p = base;
  p.name = base.name + "_fails_" + to_string(e);
  p.source = base.name + " whose " + std::string(to_string(e)) + " always fails";
  p.classes = base.classes;
  p.classes.push_back(PC::kEvaluationErrors);
  if (e == NlpEvaluation::kHessian) p.classes.push_back(PC::kExactHessian);
  p.expect = Expect::kEvaluationError;
  p.failing = e;
  return p;
}

}  // namespace

const std::vector<TestProblem>& optimal_problems() {
  static const std::vector<TestProblem> v = {hs006(), hs007(), hs021(), hs035(), hs039(),
                                             hs040(), hs048(), hs071(), hs076(), rosenbrock_disk(),
                                             rosenbrock_bound(), eq_qp(), degenerate()};
  return v;
}

const std::vector<TestProblem>& failure_problems() {
  static const std::vector<TestProblem> v = {
      infeasible(), failing(hs035(), NlpEvaluation::kObjective),
      failing(hs035(), NlpEvaluation::kGradient), failing(hs035(), NlpEvaluation::kConstraints),
      failing(hs035(), NlpEvaluation::kJacobian), failing(hs071(), NlpEvaluation::kHessian),
      failing(rosenbrock_bound(), NlpEvaluation::kObjective),
      failing(rosenbrock_bound(), NlpEvaluation::kGradient)};
  return v;
}

const TestProblem& problem(const std::string& name) {
  for (const auto* list : {&optimal_problems(), &failure_problems()})
    for (const auto& p : *list)
      if (p.name == name) return p;
  std::fprintf(stderr, "unknown test problem %s\n", name.c_str());
  std::abort();
}

// ---------------------------------------------------------------------------------------------

TestNlp::TestNlp(const TestProblem& p, bool hessian, int fail_mode)
    : p_(p), hessian_(hessian), fail_mode_(fail_mode) {}

void TestNlp::bounds(VectorRef x_lb, VectorRef x_ub, VectorRef g_lb, VectorRef g_ub) const {
  x_lb = p_.x_lb, x_ub = p_.x_ub, g_lb = p_.g_lb, g_ub = p_.g_ub;
}

bool TestNlp::failing(NlpEvaluation e, double* out, int size) const {
  if (p_.expect != Expect::kEvaluationError || p_.failing != e) return false;
  if (fail_mode_ == 2) throw std::runtime_error("deliberate failure in " + std::string(to_string(e)));
  if (fail_mode_ == 0)
    for (int i = 0; i < size; ++i) out[i] = std::numeric_limits<double>::quiet_NaN();
  return true;
}

bool TestNlp::objective(const ConstVectorRef& x, double& f) const {
  f = p_.f(x);
  if (failing(NlpEvaluation::kObjective, &f, 1)) return fail_mode_ == 0;
  return true;
}
bool TestNlp::gradient(const ConstVectorRef& x, VectorRef grad) const {
  grad = p_.grad(x);
  if (failing(NlpEvaluation::kGradient, grad.data(), p_.n)) return fail_mode_ == 0;
  return true;
}
bool TestNlp::constraints(const ConstVectorRef& x, VectorRef g) const {
  g = p_.g(x);
  if (failing(NlpEvaluation::kConstraints, g.data(), p_.m)) return fail_mode_ == 0;
  return true;
}
SparsityPattern TestNlp::jacobian_structure() const {
  SparsityPattern s;
  for (int i = 0; i < p_.m; ++i)
    for (int j = 0; j < p_.n; ++j) s.add(i, j);
  return s;
}
bool TestNlp::jacobian(const ConstVectorRef& x, VectorRef values) const {
  const MatrixXd J = p_.jac(x);
  int k = 0;
  for (int i = 0; i < p_.m; ++i)
    for (int j = 0; j < p_.n; ++j) values[k++] = J(i, j);
  if (failing(NlpEvaluation::kJacobian, values.data(), k)) return fail_mode_ == 0;
  return true;
}
SparsityPattern TestNlp::hessian_structure() const {
  SparsityPattern s;
  for (int i = 0; i < p_.n; ++i)
    for (int j = 0; j <= i; ++j) s.add(i, j);
  return s;
}
bool TestNlp::hessian(const ConstVectorRef& x, double sigma, const ConstVectorRef& lambda,
                      VectorRef values) const {
  const MatrixXd H = p_.hess(x, sigma, lambda);
  int k = 0;
  for (int i = 0; i < p_.n; ++i)
    for (int j = 0; j <= i; ++j) values[k++] = H(i, j);
  if (failing(NlpEvaluation::kHessian, values.data(), k)) return fail_mode_ == 0;
  return true;
}
bool TestNlp::on_iteration(const NlpIteration&) const {
  ++callbacks_;
  return stop_after_ < 0 || callbacks_ <= stop_after_;
}

// ---------------------------------------------------------------------------------------------

void LuksanVlcek1::bounds(VectorRef x_lb, VectorRef x_ub, VectorRef g_lb, VectorRef g_ub) const {
  x_lb.setConstant(-kInf);
  x_ub.setConstant(kInf);
  g_lb.setZero();
  g_ub.setZero();
}
VectorXd LuksanVlcek1::x0() const {
  VectorXd x(n_);
  for (int i = 0; i < n_; ++i) x[i] = (i % 2 == 0) ? -1.2 : 1.0;
  return x;
}
bool LuksanVlcek1::objective(const ConstVectorRef& x, double& f) const {
  f = 0;
  for (int i = 0; i + 1 < n_; ++i) {
    const double a = x[i] * x[i] - x[i + 1], b = x[i] - 1;
    f += 100 * a * a + b * b;
  }
  return true;
}
bool LuksanVlcek1::gradient(const ConstVectorRef& x, VectorRef gr) const {
  gr.setZero();
  for (int i = 0; i + 1 < n_; ++i) {
    const double a = x[i] * x[i] - x[i + 1];
    gr[i] += 400 * x[i] * a + 2 * (x[i] - 1);
    gr[i + 1] += -200 * a;
  }
  return true;
}
bool LuksanVlcek1::constraints(const ConstVectorRef& x, VectorRef g) const {
  for (int k = 0; k + 2 < n_; ++k) {
    const double a = x[k], b = x[k + 1], c = x[k + 2];
    g[k] = 3 * b * b * b + 2 * c - 5 + std::sin(b - c) * std::sin(b + c) + 4 * b -
           a * std::exp(a - b) - 3;
  }
  return true;
}
SparsityPattern LuksanVlcek1::jacobian_structure() const {
  SparsityPattern s;
  for (int k = 0; k + 2 < n_; ++k)
    for (int j = 0; j < 3; ++j) s.add(k, k + j);
  return s;
}
bool LuksanVlcek1::jacobian(const ConstVectorRef& x, VectorRef v) const {
  for (int k = 0; k + 2 < n_; ++k) {
    const double a = x[k], b = x[k + 1], c = x[k + 2], e = std::exp(a - b);
    v[3 * k] = -(1 + a) * e;
    v[3 * k + 1] = 9 * b * b + std::sin(2 * b) + 4 + a * e;
    v[3 * k + 2] = 2 - std::sin(2 * c);
  }
  return true;
}
SparsityPattern LuksanVlcek1::hessian_structure() const {
  SparsityPattern s;  // entry 2i: (i,i); entry 2i-1: (i,i-1)
  for (int i = 0; i < n_; ++i) {
    if (i > 0) s.add(i, i - 1);
    s.add(i, i);
  }
  return s;
}
bool LuksanVlcek1::hessian(const ConstVectorRef& x, double s, const ConstVectorRef& l,
                           VectorRef v) const {
  v.setZero();
  auto diag = [&](int i) -> double& { return v[2 * i]; };
  auto sub = [&](int i) -> double& { return v[2 * i - 1]; };  // (i, i-1)
  for (int i = 0; i + 1 < n_; ++i) {
    diag(i) += s * (1200 * x[i] * x[i] - 400 * x[i + 1] + 2);
    sub(i + 1) += s * (-400 * x[i]);
    diag(i + 1) += s * 200;
  }
  for (int k = 0; k + 2 < n_; ++k) {
    const double a = x[k], b = x[k + 1], c = x[k + 2], e = std::exp(a - b);
    diag(k) += l[k] * (-(2 + a) * e);
    sub(k + 1) += l[k] * ((1 + a) * e);
    diag(k + 1) += l[k] * (18 * b + 2 * std::cos(2 * b) - a * e);
    diag(k + 2) += l[k] * (-2 * std::cos(2 * c));
  }
  return true;
}

}  // namespace romopt::optim::testing
