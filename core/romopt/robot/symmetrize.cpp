#include "romopt/robot/symmetrize.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "romopt/common/error.h"
#include "romopt/multibody/data.h"
#include "romopt/multibody/kinematics.h"

namespace romopt::robot {

namespace mb = romopt::multibody;

namespace {

const Eigen::Matrix3d kS = Eigen::Vector3d(1, -1, 1).asDiagonal();

std::string num(double x) {
  std::ostringstream s;
  s.precision(6);
  s << x;
  return s.str();
}

/// Angle between two rotations, from ‖R1 − R2‖_F = 2√2 sin(θ/2).
double rotation_angle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return 2.0 * std::asin(std::min(1.0, (a - b).norm() / (2.0 * std::sqrt(2.0))));
}

double vector_angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

Eigen::Matrix3d K(const Eigen::Vector3d& c) {
  return c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose();
}

/// A body's inertia (mass, com, rotational inertia about the com) mapped by the isometry C.
struct Inertia {
  double m = 0;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
  static Inertia of(const mb::Body& b) { return {b.mass, b.com, b.inertia_com}; }
  Inertia mapped(const MirrorMap& C) const { return {m, C.apply(c), C.R * I * C.R.transpose()}; }
  /// Mean of two spatial inertias (mass, first moment, second moment about the origin).
  static Inertia mean(const Inertia& a, const Inertia& b) {
    Inertia r;
    r.m = 0.5 * (a.m + b.m);
    if (!(r.m > 0)) return r;
    r.c = 0.5 * (a.m * a.c + b.m * b.c) / r.m;
    // each second moment first, so that a body and its exact image sum to exact zeros
    const Eigen::Matrix3d Ia = a.I + a.m * K(a.c), Ib = b.I + b.m * K(b.c);
    const Eigen::Matrix3d Io = 0.5 * (Ia + Ib);
    r.I = Io - r.m * K(r.c);
    r.I = 0.5 * (r.I + r.I.transpose()).eval();
    return r;
  }
  void store(mb::Body& b) const {
    b.mass = m;
    b.com = c;
    b.inertia_com = I;
  }
};

/// C2 ∘ C1.
MirrorMap compose(const MirrorMap& C2, const MirrorMap& C1) { return {C2.R * C1.R, C2.R * C1.p + C2.p}; }

}  // namespace

nlohmann::json SymmetrizeReport::to_json() const {
  nlohmann::json j;
  j["max_mass"] = max_mass;
  j["max_mass_body"] = max_mass_body;
  j["max_com"] = max_com;
  j["max_com_body"] = max_com_body;
  j["max_inertia"] = max_inertia;
  j["max_inertia_body"] = max_inertia_body;
  j["max_rotation"] = max_rotation;
  j["max_offset"] = max_offset;
  j["max_axis"] = max_axis;
  j["max_frame_rotation"] = max_frame_rotation;
  j["max_point"] = max_point;
  j["max_distance"] = max_distance;
  j["bodies"] = nlohmann::json::array();
  for (const auto& b : bodies)
    j["bodies"].push_back({{"body", b.body}, {"mass", b.mass}, {"com", b.com}, {"inertia", b.inertia},
                           {"rotation", b.rotation}, {"offset", b.offset}, {"axis", b.axis}});
  return j;
}

Eigen::Matrix3d snap_rotation(const Eigen::Matrix3d& R, double snap_angle) {
  const double tol = std::sin(snap_angle);
  Eigen::Matrix3d X = R;
  bool row_done[3] = {false, false, false}, col_done[3] = {false, false, false};
  int units = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      if (std::abs(R(i, j)) < 0.5) continue;
      double col = 0, row = 0;
      for (int k = 0; k < 3; ++k) {
        if (k != i) col += R(k, j) * R(k, j);
        if (k != j) row += R(i, k) * R(i, k);
      }
      if (std::sqrt(std::max(col, row)) >= tol) continue;
      // e_j is mapped to within snap_angle of ±e_i: make it exact.
      X.row(i).setZero();
      X.col(j).setZero();
      X(i, j) = R(i, j) > 0 ? 1.0 : -1.0;
      row_done[i] = col_done[j] = true;
      ++units;
    }
  if (units == 0) return R;
  int r[3], c[3], nr = 0, nc = 0;
  for (int k = 0; k < 3; ++k) {
    if (!row_done[k]) r[nr++] = k;
    if (!col_done[k]) c[nc++] = k;
  }
  if (units >= 2) {
    // the remaining entry is ±1 (orthogonality)
    if (nr == 1 && nc == 1) X(r[0], c[0]) = R(r[0], c[0]) > 0 ? 1.0 : -1.0;
    return X;
  }
  // one axis snapped: the remaining 2×2 block becomes its nearest orthogonal matrix
  const double b00 = R(r[0], c[0]), b01 = R(r[0], c[1]), b10 = R(r[1], c[0]), b11 = R(r[1], c[1]);
  if (b00 * b11 - b01 * b10 > 0) {  // [a −b; b a]
    double a = 0.5 * (b00 + b11), b = 0.5 * (b10 - b01);
    const double n = std::hypot(a, b);
    a /= n;
    b /= n;
    X(r[0], c[0]) = a, X(r[0], c[1]) = -b, X(r[1], c[0]) = b, X(r[1], c[1]) = a;
  } else {  // [a b; b −a]
    double a = 0.5 * (b00 - b11), b = 0.5 * (b10 + b01);
    const double n = std::hypot(a, b);
    a /= n;
    b /= n;
    X(r[0], c[0]) = a, X(r[0], c[1]) = b, X(r[1], c[0]) = b, X(r[1], c[1]) = -a;
  }
  return X;
}

std::vector<int> mirror_bodies(const RobotSpec& spec, const mb::Model& model) {
  const std::string where = spec.spec_file + ":/mirror";
  if (spec.mirror_v.size() != model.nv)
    throw InputError(where, "the mirror map has " + std::to_string(spec.mirror_v.size()) + " velocity entries, the model " +
                                std::to_string(model.nv));
  std::vector<int> mir(model.nbodies(), -1);
  for (int a = 0; a < model.nbodies(); ++a) {
    const mb::Body& A = model.bodies[a];
    const int b = model.v_body[spec.mirror_v.index[A.idx_v]];
    const mb::Body& B = model.bodies[b];
    bool ok = B.type == A.type && B.nv == A.nv;
    for (int k = 0; ok && k < A.nv; ++k) ok = spec.mirror_v.index[A.idx_v + k] - B.idx_v == k;
    if (!ok)
      throw InputError(where, "the mirror maps the joint of body '" + A.name + "' onto that of '" + B.name +
                                  "', which is of another kind (or not coordinate by coordinate)");
    mir[a] = b;
  }
  for (int a = 0; a < model.nbodies(); ++a) {
    const int pa = model.bodies[a].parent, pb = model.bodies[mir[a]].parent;
    if ((pa < 0) != (pb < 0) || (pa >= 0 && mir[pa] != pb))
      throw InputError(where, "the mirror maps body '" + model.bodies[a].name + "' onto '" + model.bodies[mir[a]].name +
                                  "' but not its parent onto the image's parent");
  }
  return mir;
}

std::vector<MirrorMap> body_mirror_maps(const RobotSpec& spec, const mb::Model& model) {
  const std::vector<int> mir = mirror_bodies(spec, model);
  const Eigen::VectorXd q0 = model.neutral();
  const Eigen::VectorXd q1 = spec.mirror_q.apply(q0);
  mb::Data<double> d0(model), d1(model);
  mb::forwardKinematics<double>(model, d0, q0);
  mb::forwardKinematics<double>(model, d1, q1);
  std::vector<MirrorMap> C(model.nbodies());
  for (int a = 0; a < model.nbodies(); ++a) {
    const int b = mir[a];
    // C = T_b(q1)⁻¹ · S · T_a(q0)
    const Eigen::Matrix3d Rb = d1.oR[b];
    C[a].R = Rb.transpose() * kS * d0.oR[a];
    C[a].p = Rb.transpose() * (kS * d0.op[a] - d1.op[b]);
  }
  return C;
}

namespace {

/// What symmetrization cannot fix: gravity off the x-z plane, or mirror-image joints whose
/// armature or damping differ.
void check_symmetrizable(const RobotSpec& spec, const mb::Model& model, const std::vector<int>& mir,
                         const std::string& where) {
  const int nb = model.nbodies();
  if (std::abs(model.gravity.y()) > 0)
    throw InputError(where, "gravity has a y component (" + num(model.gravity.y()) +
                                "): the model cannot be symmetric under the x-z reflection");
  for (int a = 0; a < nb; ++a) {
    const mb::Body& A = model.bodies[a];
    const mb::Body& B = model.bodies[mir[a]];
    for (int k = 0; k < A.nv; ++k) {
      const int va = A.idx_v + k, vb = B.idx_v + k;
      auto differ = [](double x, double y) { return std::abs(x - y) > 1e-12 * std::max({1.0, std::abs(x), std::abs(y)}); };
      if (differ(model.v_armature[va], model.v_armature[vb]) || differ(model.v_damping[va], model.v_damping[vb]))
        throw InputError(where, "the armature or damping of '" + spec.v_names[va] + "' and its mirror image '" +
                                    spec.v_names[vb] + "' differ; make them equal in the spec (or URDF)");
    }
  }

}

/// 1. Every body's placement rotation and every frame's rotation snapped (opt.snap_angle).
void snap_rotations(mb::Model& model, const SymmetrizeOptions& opt, SymmetrizeReport& rep) {
  const int nb = model.nbodies();
  for (int a = 0; a < nb; ++a) {
    mb::Body& A = model.bodies[a];
    rep.bodies[a].body = A.name;
    A.R_parent = snap_rotation(A.R_parent, opt.snap_angle);
  }
  for (mb::Frame& f : model.frames) {
    if (f.body < 0) continue;
    const Eigen::Matrix3d R = snap_rotation(f.R, opt.snap_angle);
    rep.max_frame_rotation = std::max(rep.max_frame_rotation, rotation_angle(R, f.R));
    f.R = R;
  }

}

/// 2. placements and axes, 3. inertias of every mirror pair, in tree order (a parent pair comes
/// first), each replaced by the mean of itself and its partner's reflection; returns per body
/// the map from its coordinates into its mirror image's (C_A).
std::vector<MirrorMap> symmetrize_pairs(const RobotSpec& spec, mb::Model& model, const std::vector<int>& mir,
                                        const SymmetrizeOptions& opt, const std::string& where) {
  const int nb = model.nbodies();
  const MirrorMap world{kS, Eigen::Vector3d::Zero()};
  std::vector<MirrorMap> C(nb);
  std::vector<bool> done(nb, false);
  for (int a = 0; a < nb; ++a) {
    if (done[a]) continue;
    const int b = mir[a];
    mb::Body& A = model.bodies[a];
    mb::Body& B = model.bodies[b];
    const std::string pair = "bodies '" + A.name + "' and '" + B.name + "'";
    const MirrorMap Cp = A.parent < 0 ? world : C[A.parent];  // pA coordinates → pB coordinates
    const MirrorMap Cp_inv = Cp.inverse();
    // offsets
    const Eigen::Vector3d img = Cp.apply(A.p_parent);
    if ((B.p_parent - img).norm() > opt.max_offset)
      throw InputError(where, "the joint offsets of " + pair + " differ by " + num((B.p_parent - img).norm()) +
                                  " m after reflection (more than max_offset): is the mirror map right?");
    B.p_parent = 0.5 * (B.p_parent + img);
    if (a != b) A.p_parent = Cp_inv.apply(B.p_parent);
    // C_A = P_B⁻¹ ∘ C_pA ∘ P_A
    const MirrorMap PA{A.R_parent, A.p_parent}, PB{B.R_parent, B.p_parent};
    C[a] = compose(PB.inverse(), compose(Cp, PA));
    C[a].p.setZero();  // zero up to round-off by the offsets above
    C[b] = C[a].inverse();
    // axes
    if (A.type != mb::JointType::kFreeFlyer) {
      const double sigma = spec.mirror_v.sign[B.idx_v] * (A.type == mb::JointType::kRevolute ? -1.0 : 1.0);
      const Eigen::Vector3d target = sigma * (C[a].R * A.axis);
      const double mismatch = vector_angle(B.axis, target);
      if (mismatch > opt.max_axis_mismatch)
        throw InputError(where, "the joint axes of " + pair + " are not mirror images (off by " + num(mismatch) +
                                    " rad after reflection): is the mirror map (its signs) right?");
      if (mismatch > 0) {
        B.axis = (B.axis + target).normalized();
        if (a != b) A.axis = (sigma * (C[b].R * B.axis)).normalized();
      }
    }
    // inertias
    const Inertia IA = Inertia::of(A), IB = Inertia::of(B);
    const double mmax = std::max(IA.m, IB.m);
    if (mmax > 0 && std::abs(IA.m - IB.m) > opt.max_relative_mass * mmax)
      throw InputError(where, "the masses of " + pair + " differ by more than max_relative_mass (" + num(IA.m) +
                                  " vs " + num(IB.m) + " kg)");
    const Inertia imgA = IA.mapped(C[a]);
    if (IA.m > 0 && IB.m > 0 && (imgA.c - IB.c).norm() > opt.max_offset)
      throw InputError(where, "the centres of mass of " + pair + " differ by " + num((imgA.c - IB.c).norm()) +
                                  " m after reflection (more than max_offset)");
    const Inertia mean = Inertia::mean(IB, imgA);
    mean.store(B);
    if (a != b) mean.mapped(C[b]).store(A);
    done[a] = done[b] = true;
  }

  return C;
}

/// The report's per-body changes and their largest.
void report_bodies(const mb::Model& model_in, const mb::Model& model, SymmetrizeReport& rep) {
  const int nb = model.nbodies();
  for (int a = 0; a < nb; ++a) {
    const mb::Body& o = model_in.bodies[a];
    const mb::Body& n = model.bodies[a];
    BodyChange& c = rep.bodies[a];
    c.mass = std::abs(n.mass - o.mass);
    c.com = (n.mass > 0 || o.mass > 0) ? (n.com - o.com).norm() : 0.0;
    c.inertia = (n.inertia_com - o.inertia_com).cwiseAbs().maxCoeff();
    c.rotation = rotation_angle(n.R_parent, o.R_parent);
    c.offset = (n.p_parent - o.p_parent).norm();
    c.axis = vector_angle(n.axis, o.axis);
    auto upd = [&](double v, double& m, std::string* name) {
      if (v > m) {
        m = v;
        if (name) *name = n.name;
      }
    };
    upd(c.mass, rep.max_mass, &rep.max_mass_body);
    upd(c.com, rep.max_com, &rep.max_com_body);
    upd(c.inertia, rep.max_inertia, &rep.max_inertia_body);
    upd(c.rotation, rep.max_rotation, nullptr);
    upd(c.offset, rep.max_offset, nullptr);
    upd(c.axis, rep.max_axis, nullptr);
  }

}

/// 4. The spec's points (contact points, loop-closure anchors and distances), averaged in body
/// coordinates with their partners' reflections.
void symmetrize_points(RobotSpec& spec, const mb::Model& model, const std::vector<int>& mir,
                       const std::vector<MirrorMap>& C, const SymmetrizeOptions& opt, SymmetrizeReport& rep,
                       const std::string& where) {
  const auto frame_of = [&](const std::string& name) -> const mb::Frame& { return model.frames[model.frameId(name, spec.spec_file)]; };
  const auto to_body = [&](const mb::Frame& f, const Eigen::Vector3d& x) { return Eigen::Vector3d(f.R * x + f.p); };
  const auto from_body = [&](const mb::Frame& f, const Eigen::Vector3d& x) { return Eigen::Vector3d(f.R.transpose() * (x - f.p)); };
  // Averages point xa (frame fa) and point xb (frame fb, on the image body); returns the moves.
  const auto average = [&](const mb::Frame& fa, Eigen::Vector3d& xa, const mb::Frame& fb, Eigen::Vector3d& xb,
                           const std::string& what) {
    if (fa.body < 0 || fb.body < 0 || mir[fa.body] != fb.body)
      throw InputError(where, what + ": its frames are not on mirror-image bodies");
    const Eigen::Vector3d img = from_body(fb, C[fa.body].apply(to_body(fa, xa)));
    if ((img - xb).norm() > opt.max_offset)
      throw InputError(where, what + ": the points differ by " + num((img - xb).norm()) +
                                  " m after reflection (more than max_offset)");
    // already mirror images up to the round-off of the frame transforms: keep the numbers
    if ((img - xb).norm() <= 1e-14 * std::max(1.0, xb.norm())) return;
    const Eigen::Vector3d nb_ = 0.5 * (xb + img);
    const Eigen::Vector3d na = from_body(fa, C[fb.body].apply(to_body(fb, nb_)));
    rep.max_point = std::max({rep.max_point, (na - xa).norm(), (nb_ - xb).norm()});
    xa = na;
    xb = nb_;
  };
  for (size_t f = 0; f < spec.feet.size(); ++f) {
    const size_t g = static_cast<size_t>(spec.mirror_feet[f]);
    if (g < f) continue;
    FootSpec& F = spec.feet[f];
    FootSpec& G = spec.feet[g];
    if (F.points.size() != G.points.size())
      throw InputError(where, "feet '" + F.name + "' and '" + G.name + "' have different numbers of points");
    for (size_t k = 0; k < F.points.size(); ++k) {
      auto& pa = F.points[k];
      auto& pb = G.points[k];
      Eigen::Vector3d xa = pa.point, xb = pb.point;
      average(frame_of(pa.frame), xa, frame_of(pb.frame), xb, "contact points '" + pa.name + "' and '" + pb.name + "'");
      if (f == g) xa = xb;  // its own image: the mean
      pa.point = xa;
      pb.point = xb;
    }
  }
  const auto body_of = [&](const std::string& frame) { return frame_of(frame).body; };
  std::vector<bool> ldone(spec.loop_closures.size(), false);
  for (size_t i = 0; i < spec.loop_closures.size(); ++i) {
    if (ldone[i]) continue;
    LoopClosureSpec& L = spec.loop_closures[i];
    const int ia = body_of(L.frame_a), ib = body_of(L.frame_b);
    int partner = -1;
    bool swapped = false;
    for (size_t k = 0; k < spec.loop_closures.size(); ++k) {
      const LoopClosureSpec& M = spec.loop_closures[k];
      const int ka = body_of(M.frame_a), kb = body_of(M.frame_b);
      const bool straight = ia >= 0 && ib >= 0 && ka == mir[ia] && kb == mir[ib];
      const bool swap = ia >= 0 && ib >= 0 && kb == mir[ia] && ka == mir[ib];
      if (!straight && !swap) continue;
      if (partner >= 0)
        throw InputError(where, "loop closure '" + L.name + "' has more than one mirror image ('" +
                                    spec.loop_closures[partner].name + "', '" + M.name + "')");
      partner = static_cast<int>(k);
      swapped = !straight;
    }
    if (partner < 0) throw InputError(where, "loop closure '" + L.name + "' has no mirror image among the loop closures");
    LoopClosureSpec& M = spec.loop_closures[partner];
    const std::string what = "loop closures '" + L.name + "' and '" + M.name + "'";
    Eigen::Vector3d& mb_a = swapped ? M.point_b : M.point_a;
    Eigen::Vector3d& mb_b = swapped ? M.point_a : M.point_b;
    const std::string& mf_a = swapped ? M.frame_b : M.frame_a;
    const std::string& mf_b = swapped ? M.frame_a : M.frame_b;
    if (partner == static_cast<int>(i) && !swapped) {
      // its own image, point by point
      Eigen::Vector3d xa = L.point_a, ya = L.point_a, xb = L.point_b, yb = L.point_b;
      average(frame_of(L.frame_a), xa, frame_of(L.frame_a), ya, what);
      average(frame_of(L.frame_b), xb, frame_of(L.frame_b), yb, what);
      L.point_a = ya;
      L.point_b = yb;
    } else if (partner == static_cast<int>(i)) {
      // a ↔ b of itself
      Eigen::Vector3d xa = L.point_a, xb = L.point_b;
      average(frame_of(L.frame_a), xa, frame_of(L.frame_b), xb, what);
      L.point_a = xa;
      L.point_b = xb;
    } else {
      Eigen::Vector3d xa = L.point_a, ya = mb_a, xb = L.point_b, yb = mb_b;
      average(frame_of(L.frame_a), xa, frame_of(mf_a), ya, what);
      average(frame_of(L.frame_b), xb, frame_of(mf_b), yb, what);
      L.point_a = xa;
      L.point_b = xb;
      mb_a = ya;
      mb_b = yb;
      const double dist = 0.5 * (L.distance + M.distance);
      rep.max_distance = std::max({rep.max_distance, std::abs(dist - L.distance), std::abs(dist - M.distance)});
      if (std::abs(L.distance - M.distance) > opt.max_offset)
        throw InputError(where, what + ": the distances differ by more than max_offset");
      L.distance = M.distance = dist;
    }
    ldone[i] = ldone[partner] = true;
  }
}

/// The check: S T_A(q) = T_B(mirror q) C_A at random states.
void check_reflection(const RobotSpec& spec, const mb::Model& model, const std::vector<int>& mir,
                      const std::vector<MirrorMap>& C, const std::string& where) {
  const int nb = model.nbodies();
  mb::Data<double> d(model), dm(model);
  for (unsigned seed = 1; seed <= 2; ++seed) {
    const Eigen::VectorXd q = mb::randomConfiguration(model, 7919u * seed);
    mb::forwardKinematics<double>(model, d, q);
    mb::forwardKinematics<double>(model, dm, Eigen::VectorXd(spec.mirror_q.apply(q)));
    for (int a = 0; a < nb; ++a) {
      const int b = mir[a];
      const double eR = (kS * d.oR[a] - dm.oR[b] * C[a].R).norm();
      const double ep = (kS * d.op[a] - (dm.oR[b] * C[a].p + dm.op[b])).norm();
      if (eR > 1e-10 || ep > 1e-10 * std::max(1.0, d.op[a].norm()))
        throw InputError(where, "after symmetrization the mirror still does not reflect body '" + model.bodies[a].name +
                                    "' onto '" + model.bodies[b].name + "' (off by " + num(std::max(eR, ep)) +
                                    "): the mirror map of the base or a joint's sign does not fit the model");
    }
  }
}

}  // namespace

SymmetrizedRobot symmetrize(const RobotSpec& spec_in, const mb::Model& model_in, const SymmetrizeOptions& opt) {
  SymmetrizedRobot out{spec_in, model_in, {}};
  RobotSpec& spec = out.spec;
  mb::Model& model = out.model;
  SymmetrizeReport& rep = out.report;
  const std::string where = spec.spec_file + ":/mirror";
  const std::vector<int> mir = mirror_bodies(spec, model);
  check_symmetrizable(spec, model, mir, where);
  rep.bodies.resize(model.nbodies());
  snap_rotations(model, opt, rep);
  const std::vector<MirrorMap> C = symmetrize_pairs(spec, model, mir, opt, where);
  report_bodies(model_in, model, rep);
  symmetrize_points(spec, model, mir, C, opt, rep, where);
  spec.symmetrized = true;
  check_reflection(spec, model, mir, C, where);
  return out;
}

}  // namespace romopt::robot
