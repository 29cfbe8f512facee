#pragma once
// Internals of WalkingProblem: its constraint blocks and evaluation workspace.
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "romopt/multibody/multibody.h"
#include "romopt/rom/rom.h"
#include "romopt/trajopt/walking_problem.h"

namespace romopt::trajopt {

enum class BlockKind {
  kLinear,      ///< g = A x_in + b (friction, CoP, v-defect, height, planar periodicity)
  kDynamics,    ///< knot: M v̇ + h − B u − Jᵀλ                       [q v v̇ u λ]
  kKinematics,  ///< knot: φ, J v, J v̇ + J̇ v                         [q v v̇]
  kQuatNorm,    ///< knot: ‖quat‖² − 1                                [q]
  kRom,         ///< knot: J_r v̇ + J̇_r v − Θd φd − B τ               [q v v̇ τ]
  kColQ,        ///< interval: V(q_c, q̇_c) − v_c − J(q_c)ᵀγ          [q v v̇ q' v' v̇' γ]
  kColDynamics, ///< interval: dynamics at the collocation point     [q v v̇ q' v' v̇' u u' v̇_c λ_c]
  kColVelocity, ///< kColQ's F on its collocation point z: V(q, q̇) − v − J(q̂)ᵀγ  [q q̇ v γ]
  kImpact,      ///< M(v⁺ − v⁻) − J_impᵀΛ ; J_imp v⁺                 [q v v⁺ Λ]
  kLanding,     ///< swing foot points − landing anchors             [q]
  kPeriodicQ,   ///< floating base: q₀ ⊖ mirror(T⁻¹ q_{N−1})         [q₀ q_{N−1}]
  kClearance,   ///< n · swing foot reference point                  [q]
  kSwingSpline, ///< knot k: p_sw(q_k) − spline(t_k; p_sw(q₀), landing) [q₀ q_k]
};

struct WalkingProblem::Block {
  BlockKind kind = BlockKind::kLinear;
  std::string name;
  int index = 0;  ///< knot or interval
  int row = 0, rows = 0;
  std::vector<Range> inputs;
  int cols = 0;
  std::vector<std::pair<int, int>> pattern;  ///< local (row, col) entries of the Jacobian
  int nnz_offset = 0;
  Eigen::MatrixXd A;  ///< kLinear
  Eigen::VectorXd b;  ///< kLinear
  Eigen::VectorXd lb, ub;
  // Hessian (walking_hessian.cpp): the local columns whose Jacobian column is perturbed (a vertex
  // cover of the block's second-derivative graph) and the block's lower-triangle entries.
  struct HessianEntry {
    int i, j;  ///< local columns (global column of i ≥ that of j)
    int nnz;   ///< index into the problem's Hessian values
  };
  std::vector<int> hess_cover;
  std::vector<HessianEntry> hess;
  // The collocation blocks are compositions g(x) = F(z(x)) of the collocation point z(x)
  // (collocation_point()) and a function F of it (inner_blocks_[inner]: kColVelocity for kColQ,
  // kDynamics for kColDynamics), which the Hessian uses by the chain rule. map_cover: the local
  // columns in which z(x) is not linear (a vertex cover of its curvature graph).
  int inner = -1;
  std::vector<int> map_cover;
};

struct WalkingProblem::Workspace {
  explicit Workspace(const multibody::Model& model, const multibody::ConstraintSet& stance,
                     const multibody::ConstraintSet& impact, const multibody::ConstraintSet& landing);
  multibody::Data<double> data;
  multibody::DerivativeWorkspace dws;
  multibody::ConstraintData<double> cstance, cimpact, clanding;
  multibody::ConstraintDerivatives cd;
  multibody::PointDerivatives pd;
  SignalMotion sm;
  rom::RomEmbeddingMotion em;
  Eigen::MatrixXd T, Jloc, Dq, Dv, Dq2, Dv2, dV_dq, dV_dqd;
  Eigen::VectorXd xin, vals, qhat, qdot, qdot2, tmp;
  Eigen::VectorXd xh, vh, hcol;  // Hessian: perturbed x, values, Jᵀλ at the unperturbed point
  Eigen::MatrixXd Jp, Hcols;
  // the collocation point z(x), its Jacobian A = ∂z/∂x (sparse) and F's Jacobian ∂F/∂z; for the
  // Hessian by the chain rule: F's λ-weighted Hessian over z, the block's over x, ∂F/∂zᵀλ
  Eigen::VectorXd z, z2, zgrad, xloc;
  Eigen::SparseMatrix<double> A, A2;
  std::vector<Eigen::Triplet<double>> triplets;
  Eigen::MatrixXd Jz, Hz, Hx, HzA;
  // ROM embedding signals (they keep a mutable workspace): the problem's for the first
  // workspace, an own copy for each further thread's
  const EmbeddingSignals* signals = nullptr;
  std::unique_ptr<EmbeddingSignals> own_signals;
  // hessian(): per-block λ-weighted values (b.hess order) and state (0 skip, 1 ok, −1 failed)
  std::vector<Eigen::VectorXd> hblock;
  std::vector<signed char> hstate;
  // caches of the last evaluation
  Eigen::VectorXd x_g, x_j, g, jac;
  bool g_valid = false, j_valid = false, ok = false;
};

}  // namespace romopt::trajopt
