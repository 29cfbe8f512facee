#include "mujoco_simulator.h"

#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <cstring>
#include <memory>

#include "romopt/common/error.h"
#include "romopt/multibody/model.h"
#include "romopt/robot/robot_spec.h"

namespace romopt::sim::mujoco_internal {

namespace {

// MuJoCo's default error handler prints, writes MUJOCO_LOG.TXT and exit()s the process; its
// warning handler prints and writes the log. Ours throw (errors) or remember the text (warnings);
// the callers turn them into romopt errors naming the plugin. (The engine is C compiled with
// unwind tables on x86-64, so the exception passes through it.)
thread_local std::string g_last_warning;
[[noreturn]] void on_mujoco_error(const char* msg) { throw StudyError(std::string("MuJoCo error: ") + msg); }
void on_mujoco_warning(const char* msg) { g_last_warning = msg; }

const char* warning_name(int i) {
  switch (i) {
    case mjWARN_INERTIA: return "(near) singular inertia matrix";
    case mjWARN_CONTACTFULL: return "too many contacts";
    case mjWARN_CNSTRFULL: return "too many constraints";
    case mjWARN_VGEOMFULL: return "too many visual geoms";
    case mjWARN_BADQPOS: return "bad number in qpos (the state diverged)";
    case mjWARN_BADQVEL: return "bad number in qvel (the state diverged)";
    case mjWARN_BADQACC: return "bad number in qacc (the dynamics diverged)";
    case mjWARN_BADCTRL: return "bad number in ctrl";
    default: return "warning";
  }
}

}  // namespace

MujocoSimulator::MujocoSimulator(const MujocoOptions& options) : options_(options) {
  mju_user_error = on_mujoco_error;
  mju_user_warning = on_mujoco_warning;
}

MujocoSimulator::~MujocoSimulator() { free_engine(); }

std::string MujocoSimulator::engine() const { return std::string("mujoco ") + mj_versionString(); }

void MujocoSimulator::free_engine() {
  if (d_) mj_deleteData(d_);
  if (m_) mj_deleteModel(m_);
  d_ = nullptr;
  m_ = nullptr;
}

void MujocoSimulator::do_load() {
  free_engine();
  const multibody::Model& model = this->model();
  const robot::RobotSpec& spec = this->spec();
  mjcf_ = make_mjcf(spec, model, terrain(), options_, where(), names_);

  // load from an in-memory file (VFS): nothing is written to disk
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* file = "romopt_robot.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), file, static_cast<int>(mjcf_.size())) != 0)
    throw StudyError(where() + ": load: could not allocate MuJoCo's virtual file");
  const int fi = mj_findFileVFS(vfs.get(), file);
  std::memcpy(vfs->filedata[fi], mjcf_.data(), mjcf_.size());
  char err[1000] = "";
  try {
    m_ = mj_loadXML(file, vfs.get(), err, sizeof(err));
  } catch (const StudyError& e) {
    mj_deleteVFS(vfs.get());
    throw StudyError(where() + ": load: " + e.what());
  }
  mj_deleteVFS(vfs.get());
  if (!m_) throw InputError(where() + ": load", std::string("MuJoCo rejected the generated model of robot '") +
                                                     spec.name + "': " + err);
  // loop closures: ‖p_a − p_b‖ = L, i.e. tendon length − length at qpos0 = L − length0
  for (size_t i = 0; i < names_.loop_tendons.size(); ++i) {
    const int t = mj_name2id(m_, mjOBJ_TENDON, names_.loop_tendons[i].c_str());
    const int e = mj_name2id(m_, mjOBJ_EQUALITY, names_.loop_tendons[i].c_str());
    m_->eq_data[e * mjNEQDATA + 0] = names_.loop_lengths[i] - m_->tendon_length0[t];
  }
  d_ = mj_makeData(m_);

  // coordinate maps (by name)
  floating_ = model.base == multibody::BaseType::kFloating;
  qpos_of_q_.assign(model.nq, -1);
  dof_of_v_.assign(model.nv, -1);
  for (const auto& j : model.joints) {
    const int id = mj_name2id(m_, mjOBJ_JOINT, j.name.c_str());
    if (id < 0) throw StudyError(where() + ": load: joint '" + j.name + "' missing from the generated model");
    if (j.urdf_type == "floating") {
      base_qpos_ = m_->jnt_qposadr[id];
      base_dof_ = m_->jnt_dofadr[id];
      continue;
    }
    qpos_of_q_[j.idx_q] = m_->jnt_qposadr[id];
    dof_of_v_[j.idx_v] = m_->jnt_dofadr[id];
  }
  if (m_->nq != model.nq || m_->nv != model.nv || m_->nu != spec.nu)
    throw StudyError(where() + ": load: the generated model has nq/nv/nu " + std::to_string(m_->nq) + "/" +
                     std::to_string(m_->nv) + "/" + std::to_string(m_->nu) + ", the robot " +
                     std::to_string(model.nq) + "/" + std::to_string(model.nv) + "/" + std::to_string(spec.nu));
  for (int i = 0; i < spec.nu; ++i)
    if (mj_name2id(m_, mjOBJ_ACTUATOR, names_.actuators[i].c_str()) != i)
      throw StudyError(where() + ": load: actuator order differs from the spec's");
  body_of_model_.clear();
  for (const auto& b : model.bodies) {  // a planar base's massless virtual bodies are joints of the next body
    const int id = mj_name2id(m_, mjOBJ_BODY, b.name.c_str());
    if (id < 0 && b.mass > 0) throw StudyError(where() + ": load: body '" + b.name + "' missing from the generated model");
    body_of_model_.push_back(id);
  }
  contact_geom_.clear();
  geom_contact_.assign(m_->ngeom, -1);
  for (size_t i = 0; i < names_.contact_geoms.size(); ++i) {
    const int g = mj_name2id(m_, mjOBJ_GEOM, names_.contact_geoms[i].c_str());
    contact_geom_.push_back(g);
    geom_contact_[g] = static_cast<int>(i);
  }
  warnings_.assign(mjNWARNING, 0);
}

void MujocoSimulator::to_mujoco(const Eigen::VectorXd& q, const Eigen::VectorXd& v, double* qpos,
                                double* qvel) const {
  const multibody::Model& model = this->model();
  for (int i = 0; i < model.nq; ++i)
    if (qpos_of_q_[i] >= 0) qpos[qpos_of_q_[i]] = q[i];
  for (int i = 0; i < model.nv; ++i)
    if (dof_of_v_[i] >= 0) qvel[dof_of_v_[i]] = v[i];
  if (floating_) {
    const Eigen::Quaterniond quat(q[6], q[3], q[4], q[5]);
    const Eigen::Matrix3d R = quat.normalized().toRotationMatrix();
    double* p = qpos + base_qpos_;
    p[0] = q[0];
    p[1] = q[1];
    p[2] = q[2];
    p[3] = q[6];
    p[4] = q[3];
    p[5] = q[4];
    p[6] = q[5];
    const Eigen::Vector3d vw = R * v.segment<3>(0);
    double* w = qvel + base_dof_;
    for (int k = 0; k < 3; ++k) {
      w[k] = vw[k];
      w[3 + k] = v[3 + k];
    }
  }
}

void MujocoSimulator::from_mujoco(const double* qpos, const double* qvel, Eigen::VectorXd& q,
                                  Eigen::VectorXd& v) const {
  const multibody::Model& model = this->model();
  q.resize(model.nq);
  v.resize(model.nv);
  for (int i = 0; i < model.nq; ++i)
    if (qpos_of_q_[i] >= 0) q[i] = qpos[qpos_of_q_[i]];
  for (int i = 0; i < model.nv; ++i)
    if (dof_of_v_[i] >= 0) v[i] = qvel[dof_of_v_[i]];
  if (floating_) {
    const double* p = qpos + base_qpos_;
    const Eigen::Quaterniond quat(p[3], p[4], p[5], p[6]);
    const Eigen::Matrix3d R = quat.normalized().toRotationMatrix();
    q[0] = p[0];
    q[1] = p[1];
    q[2] = p[2];
    q[3] = p[4];
    q[4] = p[5];
    q[5] = p[6];
    q[6] = p[3];
    const double* w = qvel + base_dof_;
    v.segment<3>(0) = R.transpose() * Eigen::Vector3d(w[0], w[1], w[2]);
    v.segment<3>(3) = Eigen::Vector3d(w[3], w[4], w[5]);
  }
}

void MujocoSimulator::do_set_state(const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
  mj_resetData(m_, d_);  // forgets warm starts, contacts and warnings
  to_mujoco(q, v, d_->qpos, d_->qvel);
  warnings_.assign(mjNWARNING, 0);
  failed_ = false;
  SimState& s = mutable_state();
  s.q = q;
  s.v = v;
  mj_kinematics(m_, d_);
  read_contacts(false);
}

void MujocoSimulator::check_warnings(const char* call) {
  for (int i = 0; i < mjNWARNING; ++i) {
    const int n = d_->warning[i].number;
    if (n == warnings_[i]) continue;
    warnings_[i] = n;
    if (i == mjWARN_VGEOMFULL) continue;  // rendering only
    failed_ = true;
    std::string msg = std::string(call) + ": MuJoCo warning: " + warning_name(i);
    if (!g_last_warning.empty()) msg += " (" + g_last_warning + ")";
    msg += " at t = " + std::to_string(state().time) + " s";
    if (i == mjWARN_BADQPOS || i == mjWARN_BADQVEL || i == mjWARN_BADQACC)
      msg += "; MuJoCo reset its state: call set_state before stepping again (a smaller time_step or softer gains "
             "may help)";
    g_last_warning.clear();
    throw StudyError(where() + ": " + msg);
  }
}

void MujocoSimulator::do_step(const Eigen::VectorXd& u) {
  if (failed_)
    throw InputError(where() + ": step", "an earlier step failed (MuJoCo reset its state): call set_state first");
  for (int i = 0; i < m_->nu; ++i) d_->ctrl[i] = u[i];
  // xfrc_applied: world frame, at the body's centre of mass (xipos), as external_forces() are
  mju_zero(d_->xfrc_applied, 6 * m_->nbody);
  for (const auto& f : external_forces())
    for (int k = 0; k < 3; ++k) d_->xfrc_applied[6 * body_of_model_[f.body] + k] = f.force[k];
  try {
    mj_step(m_, d_);
  } catch (const StudyError& e) {
    failed_ = true;
    throw StudyError(where() + ": step: " + e.what());
  }
  check_warnings("step");
  SimState& s = mutable_state();
  from_mujoco(d_->qpos, d_->qvel, s.q, s.v);
  read_contacts(true);
}

void MujocoSimulator::read_contacts(bool with_forces) {
  SimState& s = mutable_state();
  for (auto& c : s.contacts) {
    c.in_contact = false;
    c.force.setZero();
  }
  if (with_forces) {
    // d_->contact and the constraint forces are those of the step just taken (computed at the
    // state it started from, and held over the step by the Euler/implicit integrators)
    for (int i = 0; i < d_->ncon; ++i) {
      const mjContact& con = d_->contact[i];
      int idx = -1;
      double sign = 1.0;  // the normal points from geom1 to geom2: the force is on geom2
      if (con.geom2 >= 0 && geom_contact_[con.geom2] >= 0) {
        idx = geom_contact_[con.geom2];
      } else if (con.geom1 >= 0 && geom_contact_[con.geom1] >= 0) {
        idx = geom_contact_[con.geom1];
        sign = -1.0;
      }
      if (idx < 0 || con.efc_address < 0) continue;
      mjtNum f[6];
      mj_contactForce(m_, d_, i, f);
      const Eigen::Vector3d fw = f[0] * Eigen::Vector3d(con.frame[0], con.frame[1], con.frame[2]) +
                                 f[1] * Eigen::Vector3d(con.frame[3], con.frame[4], con.frame[5]) +
                                 f[2] * Eigen::Vector3d(con.frame[6], con.frame[7], con.frame[8]);
      s.contacts[idx].force += sign * fw;
      if (f[0] > 0) s.contacts[idx].in_contact = true;
    }
    mj_kinematics(m_, d_);  // positions of the new state
  }
  for (size_t i = 0; i < s.contacts.size(); ++i) {
    const double* p = d_->geom_xpos + 3 * contact_geom_[i];
    s.contacts[i].position = Eigen::Vector3d(p[0], p[1], p[2]);
  }
}

}  // namespace romopt::sim::mujoco_internal
