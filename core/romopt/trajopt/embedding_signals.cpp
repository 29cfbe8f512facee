#include "romopt/trajopt/embedding_signals.h"

#include "romopt/common/error.h"
#include "romopt/multibody/multibody.h"

namespace romopt::trajopt {

namespace mb = romopt::multibody;

EmbeddingSignals::EmbeddingSignals(const robot::Robot& robot, std::vector<std::string> signals, int stance_foot,
                                   const std::string& where)
    : robot_(robot), signals_(std::move(signals)), stance_foot_(stance_foot), ws_(robot.model()), data_(robot.model()) {
  const auto& spec = robot.spec();
  const auto& model = robot.model();
  const bool planar = spec.base_type == robot::BaseType::kPlanar;
  axes_ = planar ? std::vector<int>{0, 2} : std::vector<int>{0, 1, 2};
  static const char* xyz[] = {"x", "y", "z"};
  if (stance_foot < 0 || stance_foot >= static_cast<int>(spec.feet.size()))
    throw InputError(where, "stance foot index " + std::to_string(stance_foot) + " out of range for robot '" +
                                spec.name + "'");
  const auto& foot = spec.feet[stance_foot];
  foot_frame_ = model.frameId(foot.frame, spec.spec_file);
  for (const auto& p : foot.points) foot_point_ += p.point / static_cast<double>(foot.points.size());
  base_frame_ = model.frameId(spec.base_link, spec.spec_file);
  if (signals_.empty()) throw InputError(where, "no signals given");
  for (size_t i = 0; i < signals_.size(); ++i) {
    const std::string& s = signals_[i];
    const std::string at = where + "/" + std::to_string(i);
    Entry e{Kind::kQ, size_, 0};
    if (s == "com_rel_stance_foot" || s == "base_position") {
      e.kind = s == "base_position" ? Kind::kBasePosition : Kind::kComRelFoot;
      e.size = static_cast<int>(axes_.size());
      for (int a : axes_) names_.push_back(s + "." + xyz[a]);
    } else if (s == "base_height") {
      if (spec.base_type == robot::BaseType::kFixed) throw InputError(at, "'base_height' needs a moving base");
      e.kind = Kind::kBaseHeight;
      e.size = 1;
      names_.push_back("base_height");
    } else if (s == "joints") {
      e.kind = Kind::kJoints;
      e.size = spec.nq - spec.base_nq;
      for (int k = spec.base_nq; k < spec.nq; ++k) names_.push_back("q." + spec.q_names[k]);
    } else if (s == "q") {
      if (spec.base_type == robot::BaseType::kFloating)
        throw InputError(at, "'q' is only allowed for fixed and planar bases (the floating base's quaternion "
                             "has no rate equal to v); use \"base_position\" or \"base_height\" and \"joints\"");
      e.kind = Kind::kQ;
      e.size = spec.nq;
      for (int k = 0; k < spec.nq; ++k) names_.push_back("q." + spec.q_names[k]);
    } else {
      throw InputError(at, "unknown embedding signal '" + s +
                               "' (known: com_rel_stance_foot, base_position, base_height, joints, q)");
    }
    entries_.push_back(e);
    size_ += e.size;
  }
}

std::vector<std::string> EmbeddingSignals::paper_signals(const robot::Robot& robot) {
  if (robot.spec().base_type == robot::BaseType::kFloating) return {"com_rel_stance_foot", "base_height", "joints"};
  return {"com_rel_stance_foot", "q"};
}

EmbeddingSignals EmbeddingSignals::mirrored() const {
  EmbeddingSignals m(robot_, signals_, stance_foot_);
  m.mirrored_ = !mirrored_;
  return m;
}

Eigen::VectorXd EmbeddingSignals::values(const Eigen::VectorXd& q) const {
  Eigen::VectorXd s, sd;
  velocities(q, Eigen::VectorXd::Zero(robot_.nv()), s, sd);
  return s;
}

void EmbeddingSignals::velocities(const Eigen::VectorXd& q_in, const Eigen::VectorXd& v_in, Eigen::VectorXd& s,
                                  Eigen::VectorXd& sd) const {
  const auto& spec = robot_.spec();
  const Eigen::VectorXd q = mirrored_ ? spec.mirror_q.apply(q_in) : q_in;
  const Eigen::VectorXd v = mirrored_ ? spec.mirror_v.apply(v_in) : v_in;
  const auto& model = robot_.model();
  mb::forwardKinematics<double>(model, data_, q, v);
  s.resize(size_);
  sd.resize(size_);
  for (const auto& e : entries_) {
    const int o = e.offset;
    auto point_rows = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& pd, const std::vector<int>& axes) {
      for (size_t r = 0; r < axes.size(); ++r) s(o + r) = p(axes[r]), sd(o + r) = pd(axes[r]);
    };
    switch (e.kind) {
      case Kind::kComRelFoot:
        point_rows(mb::centerOfMass<double>(model, data_) - mb::pointPosition<double>(model, data_, foot_frame_, foot_point_),
                   mb::centerOfMassVelocity<double>(model, data_) -
                       mb::pointVelocity<double>(model, data_, foot_frame_, foot_point_),
                   axes_);
        break;
      case Kind::kBasePosition:
      case Kind::kBaseHeight: {
        const Eigen::Vector3d z = Eigen::Vector3d::Zero();
        point_rows(mb::pointPosition<double>(model, data_, base_frame_, z), mb::pointVelocity<double>(model, data_, base_frame_, z),
                   e.kind == Kind::kBaseHeight ? std::vector<int>{2} : axes_);
        break;
      }
      case Kind::kJoints:
      case Kind::kQ: {
        const int q0 = e.kind == Kind::kJoints ? spec.base_nq : 0;
        const int v0 = e.kind == Kind::kJoints ? spec.base_nv : 0;
        s.segment(o, e.size) = q.segment(q0, e.size);
        sd.segment(o, e.size) = v.segment(v0, e.size);
        break;
      }
    }
  }
}

void EmbeddingSignals::motion(const Eigen::VectorXd& q_in, const Eigen::VectorXd& v_in, const Eigen::VectorXd& vd_in,
                              SignalMotion& out) const {
  const auto& spec = robot_.spec();
  const Eigen::VectorXd q = mirrored_ ? spec.mirror_q.apply(q_in) : q_in;
  const Eigen::VectorXd v = mirrored_ ? spec.mirror_v.apply(v_in) : v_in;
  const Eigen::VectorXd vd = mirrored_ ? spec.mirror_v.apply(vd_in) : vd_in;
  const auto& model = robot_.model();
  const int nv = model.nv;
  out.s.resize(size_);
  out.sd.resize(size_);
  out.sdd.resize(size_);
  out.ds_dq.setZero(size_, nv);
  out.dsd_dq.setZero(size_, nv);
  out.dsdd_dq.setZero(size_, nv);
  out.dsdd_dv.setZero(size_, nv);
  bool need_com = false, need_foot = false, need_base = false;
  for (const auto& e : entries_) {
    need_com |= e.kind == Kind::kComRelFoot;
    need_foot |= e.kind == Kind::kComRelFoot;
    need_base |= e.kind == Kind::kBasePosition || e.kind == Kind::kBaseHeight;
  }
  if (need_com) mb::comDerivatives(model, ws_, q, v, vd, com_);
  if (need_foot) mb::pointDerivatives(model, ws_, foot_frame_, foot_point_, q, v, vd, foot_);
  if (need_base) mb::pointDerivatives(model, ws_, base_frame_, Eigen::Vector3d::Zero(), q, v, vd, base_);
  const int base_nq = robot_.spec().base_nq, base_nv = robot_.spec().base_nv;
  for (const auto& e : entries_) {
    const int o = e.offset;
    auto point_rows = [&](const mb::PointDerivatives& a, const mb::PointDerivatives* b, const std::vector<int>& axes) {
      for (size_t r = 0; r < axes.size(); ++r) {
        const int ax = axes[r];
        out.s(o + r) = a.p(ax) - (b ? b->p(ax) : 0.0);
        out.sd(o + r) = a.pdot(ax) - (b ? b->pdot(ax) : 0.0);
        out.sdd(o + r) = a.pddot(ax) - (b ? b->pddot(ax) : 0.0);
        out.ds_dq.row(o + r) = a.dp_dq.row(ax);
        out.dsd_dq.row(o + r) = a.dpdot_dq.row(ax);
        out.dsdd_dq.row(o + r) = a.dpddot_dq.row(ax);
        out.dsdd_dv.row(o + r) = a.dpddot_dv.row(ax);
        if (b) {
          out.ds_dq.row(o + r) -= b->dp_dq.row(ax);
          out.dsd_dq.row(o + r) -= b->dpdot_dq.row(ax);
          out.dsdd_dq.row(o + r) -= b->dpddot_dq.row(ax);
          out.dsdd_dv.row(o + r) -= b->dpddot_dv.row(ax);
        }
      }
    };
    switch (e.kind) {
      case Kind::kComRelFoot: point_rows(com_, &foot_, axes_); break;
      case Kind::kBasePosition: point_rows(base_, nullptr, axes_); break;
      case Kind::kBaseHeight: point_rows(base_, nullptr, {2}); break;
      case Kind::kJoints:
      case Kind::kQ: {
        const int q0 = e.kind == Kind::kJoints ? base_nq : 0;
        const int v0 = e.kind == Kind::kJoints ? base_nv : 0;
        out.s.segment(o, e.size) = q.segment(q0, e.size);
        out.sd.segment(o, e.size) = v.segment(v0, e.size);
        out.sdd.segment(o, e.size) = vd.segment(v0, e.size);
        for (int k = 0; k < e.size; ++k) out.ds_dq(o + k, v0 + k) = 1.0;
        break;
      }
    }
  }
  if (mirrored_) {
    // tangent derivatives at M q map back through P_v (a tangent perturbation δ at q is P_v δ at M q)
    const Eigen::MatrixXd P = spec.mirror_v.matrix();
    out.ds_dq = out.ds_dq * P;
    out.dsd_dq = out.dsd_dq * P;
    out.dsdd_dq = out.dsdd_dq * P;
    out.dsdd_dv = out.dsdd_dv * P;
  }
}

}  // namespace romopt::trajopt
