#include "romopt/trajopt/nominal_gait.h"

#include <cmath>
#include <sstream>

#include "romopt/common/error.h"
#include "romopt/control/swing_foot_spline.h"
#include "romopt/multibody/multibody.h"
#include "romopt/robot/inverse_kinematics.h"

namespace romopt::trajopt {

namespace mb = romopt::multibody;
using robot::kHard;

Eigen::VectorXd nominal_gait(const WalkingProblem& p, NominalGaitReport* report) {
  const auto& rob = p.robot();
  const auto& spec = rob.spec();
  const auto& model = rob.model();
  const auto& geo = p.geometry();
  const auto& task = p.task();
  const auto& L = p.layout();
  const int N = p.knots();
  const bool planar = spec.base_type == robot::BaseType::kPlanar;
  const bool floating = spec.base_type == robot::BaseType::kFloating;
  const robot::Axes axes = planar ? robot::Axes{true, false, true} : robot::kXYZ;
  const double height = task.has_pelvis_height() ? task.pelvis_height : spec.standing.pelvis_height;
  const Eigen::Vector3d n = geo.normal();
  const auto& stance = spec.feet[p.options().stance_foot];
  const auto& swing = spec.feet[p.swing_foot()];
  const int fst = model.frameId(stance.frame), fsw = model.frameId(swing.frame);
  const int base = model.frameId(spec.base_link);
  const Eigen::VectorXd q_stand = rob.standing_pose();
  const Eigen::Vector3d S(1, -1, 1);
  const double bump = std::max(0.0, p.options().swing_clearance) + 0.03;

  NominalGaitReport rep;
  std::vector<Eigen::VectorXd> qs(N);
  Eigen::VectorXd q_prev = q_stand;
  for (int k = 0; k < N; ++k) {
    const double s = static_cast<double>(k) / (N - 1);
    robot::InverseKinematics ik(rob);
    for (size_t i = 0; i < stance.points.size(); ++i)
      ik.add_point_position(fst, stance.points[i].point, geo.stance_anchors[i], axes, kHard);
    if (stance.flat_axis && !planar) ik.add_frame_axis(fst, *stance.flat_axis, n, 0.0, kHard);
    for (const auto& l : spec.loop_closures)
      ik.add_distance(model.frameId(l.frame_a), l.point_a, model.frameId(l.frame_b), l.point_b, l.distance, kHard);
    for (size_t i = 0; i < swing.points.size(); ++i) {
      const Eigen::Vector3d start = S.asDiagonal() * geo.stance_anchors[i] - geo.d;
      // on the swing spline when it is constrained to it, otherwise a sine arc
      const Eigen::Vector3d target =
          p.options().swing_spline.enabled
              ? control::SwingFootSpline(start, geo.landing_anchors[i], n, p.options().swing_spline.height, task.duration)
                    .position(s * task.duration)
              : Eigen::Vector3d((1 - s) * start + s * geo.landing_anchors[i] + n * (bump * std::sin(M_PI * s)));
      ik.add_point_position(fsw, swing.points[i].point, target, axes, 1e3);
    }
    const Eigen::Vector3d pb = geo.R_plane * Eigen::Vector3d((s - 0.5) * task.stride_length, 0, 0) + n * height;
    if (spec.base_type != robot::BaseType::kFixed) {
      ik.add_point_position(base, Eigen::Vector3d::Zero(), pb, axes, 1e2);
      const Eigen::Matrix3d Rb =
          geo.R_plane * Eigen::AngleAxisd(planar ? 0.0 : s * task.turning_angle(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
      ik.add_frame_orientation(base, planar ? Eigen::Matrix3d::Identity() : Rb,
                               planar ? robot::Axes{false, true, false} : robot::kXYZ, 1e2);
    }
    Eigen::VectorXd w = Eigen::VectorXd::Zero(model.nv);
    w.tail(model.nv - spec.base_nv).setConstant(0.1);
    ik.add_posture(q_stand, w);
    Eigen::VectorXd q0 = q_prev;
    if (floating) q0.head<3>() = pb;
    const robot::IkResult r = ik.solve(q0);
    rep.max_constraint_violation = std::max(rep.max_constraint_violation, r.constraint_violation);
    if (!r.success) rep.success = false;
    qs[k] = r.q;
    q_prev = r.q;
  }
  if (report) *report = rep;
  if (!rep.success && rep.max_constraint_violation > 1e-6) {
    std::ostringstream msg;
    msg << "nominal gait: the IK could not hold the stance foot and loop closures (violation "
        << rep.max_constraint_violation << ")";
    throw StudyError(msg.str());
  }

  const double h = p.time_step();
  std::vector<Eigen::VectorXd> vs(N), vds(N);
  for (int k = 0; k + 1 < N; ++k) vs[k] = mb::difference<double>(model, qs[k], qs[k + 1]) / h;
  vs[N - 1] = vs[N - 2];
  for (int k = 0; k + 1 < N; ++k) vds[k] = (vs[k + 1] - vs[k]) / h;
  vds[N - 1] = vds[N - 2];

  Eigen::VectorXd x = Eigen::VectorXd::Zero(L.n);
  // Stance forces: the weight shared by the contact points along the world z rows.
  Eigen::VectorXd lam = Eigen::VectorXd::Zero(p.stance_set().dim());
  {
    const double fz = spec.total_mass() * 9.80665 / static_cast<double>(p.stance_set().contacts.size());
    int r = 0;
    for (const auto& c : p.stance_set().contacts)
      for (int a = 0; a < 3; ++a)
        if (c.axes[a]) {
          if (a == 2) lam(r) = fz;
          ++r;
        }
  }
  for (int k = 0; k < N; ++k) {
    const auto& kn = L.knots[k];
    x.segment(kn.q.offset, kn.q.size) = qs[k];
    x.segment(kn.v.offset, kn.v.size) = vs[k];
    x.segment(kn.vd.offset, kn.vd.size) = vds[k];
    x.segment(kn.lambda.offset, kn.lambda.size) = lam;
    if (k + 1 < N) {
      const auto& iv = L.intervals[k];
      x.segment(iv.vd.offset, iv.vd.size) = 0.5 * (vds[k] + vds[k + 1]);
      x.segment(iv.lambda.offset, iv.lambda.size) = lam;
    }
  }
  x.segment(L.vplus.offset, L.vplus.size) = spec.mirror_v.apply(vs[0]);
  return x;
}

}  // namespace romopt::trajopt
