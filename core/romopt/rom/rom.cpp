#include "romopt/rom/rom.h"

#include <cassert>
#include <cmath>

#include "romopt/common/error.h"
#include "romopt/io/atomic_file.h"
#include "romopt/io/json_file.h"
#include "romopt/plugin/registry.h"

namespace romopt::rom {

const char* to_string(Trainable t) { return t == Trainable::kBoth ? "both" : "dynamics_only"; }

BasisFactory registry_basis_factory() {
  return [](const std::string& plugin, const nlohmann::json& options, const std::string& where) {
    return std::shared_ptr<const Basis>(plugin::Registry::global().create<Basis>(plugin, options, where));
  };
}

BasisRef make_basis(const std::string& plugin, const nlohmann::json& options, const std::string& where) {
  return BasisRef{plugin, options, registry_basis_factory()(plugin, options, where)};
}

Rom::Rom(int n_y, int n_tau, BasisRef embedding, BasisRef dynamics, Trainable trainable)
    : n_y_(n_y), n_tau_(n_tau), embedding_(std::move(embedding)), dynamics_(std::move(dynamics)),
      trainable_(trainable) {
  if (n_y < 1) throw InputError("rom: n_y must be ≥ 1, got " + std::to_string(n_y));
  if (n_tau < 0) throw InputError("rom: n_tau must be ≥ 0, got " + std::to_string(n_tau));
  if (!embedding_.basis || !dynamics_.basis) throw InputError("rom: both bases must be given");
  if (dynamics_.basis->input_size() != 2 * n_y)
    throw InputError("rom: the dynamics basis '" + dynamics_.plugin + "' takes " +
                     std::to_string(dynamics_.basis->input_size()) + " inputs but (y, ẏ) has 2·n_y = " +
                     std::to_string(2 * n_y) + "; configure it for input size " + std::to_string(2 * n_y));
  theta_e_ = Eigen::MatrixXd::Zero(n_y, n_phi_e());
  theta_d_ = Eigen::MatrixXd::Zero(n_y, n_phi_d());
  B_ = Eigen::MatrixXd::Zero(n_y, n_tau);
  update_active_embedding();
}

void Rom::update_active_embedding() {
  active_e_.clear();
  for (int j = 0; j < n_phi_e(); ++j)
    if ((theta_e_.col(j).array() != 0.0).any()) active_e_.push_back(j);
  theta_e_active_.resize(n_y_, static_cast<Eigen::Index>(active_e_.size()));
  for (std::size_t k = 0; k < active_e_.size(); ++k) theta_e_active_.col(static_cast<Eigen::Index>(k)) = theta_e_.col(active_e_[k]);
}

void Rom::set_theta_e(const Eigen::MatrixXd& m) {
  assert(m.rows() == n_y_ && m.cols() == n_phi_e());
  theta_e_ = m;
  update_active_embedding();
}
void Rom::set_theta_d(const Eigen::MatrixXd& m) {
  assert(m.rows() == n_y_ && m.cols() == n_phi_d());
  theta_d_ = m;
}
void Rom::set_B(const Eigen::MatrixXd& m) {
  assert(m.rows() == n_y_ && m.cols() == n_tau_);
  B_ = m;
}

int Rom::n_theta() const {
  return (trainable_ == Trainable::kBoth ? n_y_ * n_phi_e() : 0) + n_y_ * n_phi_d();
}

Eigen::VectorXd Rom::theta() const {
  Eigen::VectorXd t(n_theta());
  int k = 0;
  if (trainable_ == Trainable::kBoth)
    for (int i = 0; i < n_y_; ++i)
      for (int j = 0; j < n_phi_e(); ++j) t[k++] = theta_e_(i, j);
  for (int i = 0; i < n_y_; ++i)
    for (int j = 0; j < n_phi_d(); ++j) t[k++] = theta_d_(i, j);
  return t;
}

void Rom::set_theta(const Eigen::Ref<const Eigen::VectorXd>& t) {
  assert(t.size() == n_theta());
  int k = 0;
  if (trainable_ == Trainable::kBoth)
    for (int i = 0; i < n_y_; ++i)
      for (int j = 0; j < n_phi_e(); ++j) theta_e_(i, j) = t[k++];
  for (int i = 0; i < n_y_; ++i)
    for (int j = 0; j < n_phi_d(); ++j) theta_d_(i, j) = t[k++];
  if (trainable_ == Trainable::kBoth) update_active_embedding();
}

int Rom::theta_e_index(int i, int j) const {
  assert(i >= 0 && i < n_y_ && j >= 0 && j < n_phi_e());
  return trainable_ == Trainable::kBoth ? i * n_phi_e() + j : -1;
}

int Rom::theta_d_index(int i, int j) const {
  assert(i >= 0 && i < n_y_ && j >= 0 && j < n_phi_d());
  return (trainable_ == Trainable::kBoth ? n_y_ * n_phi_e() : 0) + i * n_phi_d() + j;
}

namespace {
int find_feature(const Basis& b, const std::string& name) {
  const auto names = b.feature_names();
  for (std::size_t k = 0; k < names.size(); ++k)
    if (names[k] == name) return static_cast<int>(k);
  return -1;
}
}  // namespace

int Rom::embedding_feature(const std::string& name) const { return find_feature(*embedding_.basis, name); }
int Rom::dynamics_feature(const std::string& name) const { return find_feature(*dynamics_.basis, name); }

Eigen::VectorXd Rom::y(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  return theta_e_ * embedding_.basis->values(q);
}

RomEmbedding Rom::embed(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qdot) const {
  RomEmbedding e;
  embedding_.basis->eval_all(q, qdot, &e.phi_e, &e.dphi_e, &e.phi_e_dd);
  e.y = theta_e_ * e.phi_e;
  e.J = theta_e_ * e.dphi_e;
  e.ydot = e.J * qdot;
  e.jdot_qdot = theta_e_ * e.phi_e_dd;
  return e;
}

void Rom::embed_motion(const Eigen::Ref<const Eigen::VectorXd>& s, const Eigen::Ref<const Eigen::VectorXd>& sdot,
                       const Eigen::Ref<const Eigen::VectorXd>& sddot, RomEmbeddingMotion& out) const {
  assert(s.size() == n_q() && sdot.size() == n_q() && sddot.size() == n_q());
  // Only the features Θe uses (all of them for a dense Θe).
  const bool all = static_cast<int>(active_e_.size()) == n_phi_e();
  if (all) embedding_.basis->motion(s, sdot, sddot, out.phi);
  else embedding_.basis->motion_subset(s, sdot, sddot, active_e_, out.phi);
  const Eigen::MatrixXd& theta_e = all ? theta_e_ : theta_e_active_;
  const BasisMotion& m = out.phi;
  out.y.resize(n_y_);
  out.ydot.resize(n_y_);
  out.yddot.resize(n_y_);
  out.J.resize(n_y_, n_q());
  out.dydot_ds.resize(n_y_, n_q());
  out.dyddot_ds.resize(n_y_, n_q());
  out.dyddot_dsdot.resize(n_y_, n_q());
  out.y.noalias() = theta_e * m.phi;
  out.ydot.noalias() = theta_e * m.phidot;
  out.yddot.noalias() = theta_e * m.phiddot;
  out.J.noalias() = theta_e * m.J;
  out.dydot_ds.noalias() = theta_e * m.dphidot_dx;
  out.dyddot_ds.noalias() = theta_e * m.dphiddot_dx;
  out.dyddot_dsdot.noalias() = theta_e * m.dphiddot_dxdot;
}

RomEmbeddingMotion Rom::embed_motion(const Eigen::Ref<const Eigen::VectorXd>& s,
                                     const Eigen::Ref<const Eigen::VectorXd>& sdot,
                                     const Eigen::Ref<const Eigen::VectorXd>& sddot) const {
  RomEmbeddingMotion m;
  embed_motion(s, sdot, sddot, m);
  return m;
}

Eigen::VectorXd Rom::ydd(const Eigen::Ref<const Eigen::VectorXd>& y, const Eigen::Ref<const Eigen::VectorXd>& ydot,
                         const Eigen::Ref<const Eigen::VectorXd>& tau) const {
  assert(y.size() == n_y_ && ydot.size() == n_y_ && tau.size() == n_tau_);
  Eigen::VectorXd z(2 * n_y_);
  z << y, ydot;
  Eigen::VectorXd r = theta_d_ * dynamics_.basis->values(z);
  if (n_tau_ > 0) r += B_ * tau;
  return r;
}

RomDynamicsDerivatives Rom::ydd_derivatives(const Eigen::Ref<const Eigen::VectorXd>& y,
                                            const Eigen::Ref<const Eigen::VectorXd>& ydot,
                                            const Eigen::Ref<const Eigen::VectorXd>& tau) const {
  assert(y.size() == n_y_ && ydot.size() == n_y_ && tau.size() == n_tau_);
  RomDynamicsDerivatives d;
  Eigen::VectorXd z(2 * n_y_);
  z << y, ydot;
  Eigen::MatrixXd dphi;
  dynamics_.basis->eval_all(z, Eigen::VectorXd::Zero(2 * n_y_), &d.phi_d, &dphi, nullptr);
  d.ydd = theta_d_ * d.phi_d;
  if (n_tau_ > 0) d.ydd += B_ * tau;
  const Eigen::MatrixXd dz = theta_d_ * dphi;
  d.d_y = dz.leftCols(n_y_);
  d.d_ydot = dz.rightCols(n_y_);
  d.d_tau = B_;
  const int nd = n_phi_d();
  d.d_theta_d = Eigen::MatrixXd::Zero(n_y_, n_y_ * nd);
  for (int i = 0; i < n_y_; ++i) d.d_theta_d.block(i, i * nd, 1, nd) = d.phi_d.transpose();
  return d;
}

Rom Rom::mirrored(const SignedPermutation& mirror) const {
  Rom m = *this;
  m.embedding_.basis = std::make_shared<MirroredBasis>(embedding_.basis, mirror);
  m.metadata["mirrored"] = true;
  return m;
}

// ---------------------------------------------------------------------------------------------
// JSON
namespace {
nlohmann::json matrix_json(const Eigen::MatrixXd& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int i = 0; i < m.rows(); ++i) {
    nlohmann::json r = nlohmann::json::array();
    for (int j = 0; j < m.cols(); ++j) r.push_back(m(i, j));
    rows.push_back(std::move(r));
  }
  return rows;
}

nlohmann::json basis_json(const BasisRef& b) {
  return {{"plugin", b.plugin}, {"options", b.options}, {"input_size", b.basis->input_size()},
          {"size", b.basis->size()}, {"description", b.basis->description()}};
}

struct Reader {
  const nlohmann::json& root;
  std::string source;

  [[noreturn]] void fail(const std::string& ptr, const std::string& what) const {
    throw InputError(source + ":" + ptr, what);
  }
  const nlohmann::json& at(const nlohmann::json& obj, const std::string& ptr, const std::string& key) const {
    if (!obj.contains(key)) fail(ptr + "/" + key, "is missing");
    return obj.at(key);
  }
  int get_int(const nlohmann::json& obj, const std::string& ptr, const std::string& key, int min) const {
    const auto& v = at(obj, ptr, key);
    if (!v.is_number_integer()) fail(ptr + "/" + key, "must be an integer, got " + v.dump());
    const auto i = v.get<long long>();
    if (i < min) fail(ptr + "/" + key, "must be ≥ " + std::to_string(min) + ", got " + v.dump());
    return static_cast<int>(i);
  }
  std::string get_string(const nlohmann::json& obj, const std::string& ptr, const std::string& key,
                         bool required = true) const {
    if (!required && !obj.contains(key)) return "";
    const auto& v = at(obj, ptr, key);
    if (!v.is_string()) fail(ptr + "/" + key, "must be a string, got " + v.dump());
    return v.get<std::string>();
  }
  Eigen::MatrixXd matrix(const nlohmann::json& obj, const std::string& key, int rows, int cols) const {
    const std::string ptr = "/" + key;
    const auto& v = at(obj, "", key);
    if (!v.is_array() || static_cast<int>(v.size()) != rows)
      fail(ptr, "must be an array of " + std::to_string(rows) + " rows (n_y), each of " + std::to_string(cols) +
                    " numbers");
    Eigen::MatrixXd m(rows, cols);
    for (int i = 0; i < rows; ++i) {
      const auto& r = v[i];
      const std::string rp = ptr + "/" + std::to_string(i);
      if (!r.is_array() || static_cast<int>(r.size()) != cols)
        fail(rp, "must be an array of " + std::to_string(cols) + " numbers, got " +
                     (r.is_array() ? std::to_string(r.size()) + " entries" : r.dump()));
      for (int j = 0; j < cols; ++j) {
        if (!r[j].is_number()) fail(rp + "/" + std::to_string(j), "must be a number, got " + r[j].dump());
        m(i, j) = r[j].get<double>();
        if (!std::isfinite(m(i, j))) fail(rp + "/" + std::to_string(j), "must be finite");
      }
    }
    return m;
  }
  BasisRef basis(const std::string& key, const BasisFactory& factory) const {
    const std::string ptr = "/" + key;
    const auto& b = at(root, "", key);
    if (!b.is_object()) fail(ptr, "must be an object {\"plugin\", \"options\", ...}");
    BasisRef ref;
    ref.plugin = get_string(b, ptr, "plugin");
    ref.options = b.contains("options") ? b["options"] : nlohmann::json::object();
    if (!ref.options.is_object()) fail(ptr + "/options", "must be an object");
    try {
      ref.basis = factory(ref.plugin, ref.options, source + ":" + ptr);
    } catch (const InputError& e) {
      fail(ptr, std::string("cannot create basis '") + ref.plugin + "': " + e.what());
    }
    if (b.contains("input_size") && b["input_size"] != ref.basis->input_size())
      fail(ptr + "/input_size", "is " + b["input_size"].dump() + " but basis '" + ref.plugin +
                                    "' with these options takes " + std::to_string(ref.basis->input_size()) +
                                    " inputs");
    if (b.contains("size") && b["size"] != ref.basis->size())
      fail(ptr + "/size", "is " + b["size"].dump() + " but basis '" + ref.plugin + "' with these options has " +
                              std::to_string(ref.basis->size()) + " features");
    if (b.contains("description") && b["description"] != ref.basis->description())
      fail(ptr + "/description",
           "differs from what basis '" + ref.plugin +
               "' produces with these options now (was the plugin changed?); the weights would not "
               "match the features. Regenerate the file or use the plugin version that wrote it");
    return ref;
  }
};
}  // namespace

nlohmann::json Rom::to_json() const {
  return {{"schema", kSchema},
          {"robot", robot},
          {"origin", origin},
          {"n_y", n_y_},
          {"n_tau", n_tau_},
          {"trainable", to_string(trainable_)},
          {"embedding", basis_json(embedding_)},
          {"dynamics", basis_json(dynamics_)},
          {"theta_e", matrix_json(theta_e_)},
          {"theta_d", matrix_json(theta_d_)},
          {"B", matrix_json(B_)},
          {"embedding_signals", embedding_signals},
          {"metadata", metadata}};
}

Rom Rom::from_json(const nlohmann::json& j, const std::string& source, const BasisFactory& factory) {
  Reader r{j, source};
  if (!j.is_object()) r.fail("", "a ROM file must be a JSON object");
  const std::string schema = r.get_string(j, "", "schema");
  if (schema != kSchema)
    r.fail("/schema", "is \"" + schema + "\"; this romopt reads \"" + std::string(kSchema) + "\"");
  const int n_y = r.get_int(j, "", "n_y", 1);
  const int n_tau = r.get_int(j, "", "n_tau", 0);
  Trainable trainable = Trainable::kBoth;
  if (j.contains("trainable")) {
    const std::string t = r.get_string(j, "", "trainable");
    if (t == "both") trainable = Trainable::kBoth;
    else if (t == "dynamics_only") trainable = Trainable::kDynamicsOnly;
    else r.fail("/trainable", "is \"" + t + "\"; use \"both\" or \"dynamics_only\"");
  }
  BasisRef emb = r.basis("embedding", factory);
  BasisRef dyn = r.basis("dynamics", factory);
  if (dyn.basis->input_size() != 2 * n_y)
    r.fail("/dynamics", "basis '" + dyn.plugin + "' takes " + std::to_string(dyn.basis->input_size()) +
                            " inputs but (y, ẏ) has 2·n_y = " + std::to_string(2 * n_y));
  Rom rom(n_y, n_tau, std::move(emb), std::move(dyn), trainable);
  rom.theta_e_ = r.matrix(j, "theta_e", n_y, rom.n_phi_e());
  rom.update_active_embedding();
  rom.theta_d_ = r.matrix(j, "theta_d", n_y, rom.n_phi_d());
  if (n_tau > 0 || j.contains("B")) rom.B_ = r.matrix(j, "B", n_y, n_tau);
  rom.robot = r.get_string(j, "", "robot", false);
  rom.origin = r.get_string(j, "", "origin", false);
  if (j.contains("embedding_signals")) {
    const auto& es = j["embedding_signals"];
    if (!es.is_array()) r.fail("/embedding_signals", "must be an array of signal names");
    for (size_t i = 0; i < es.size(); ++i) {
      if (!es[i].is_string()) r.fail("/embedding_signals/" + std::to_string(i), "must be a string");
      rom.embedding_signals.push_back(es[i].get<std::string>());
    }
  }
  if (j.contains("metadata")) {
    if (!j["metadata"].is_object()) r.fail("/metadata", "must be an object");
    rom.metadata = j["metadata"];
  }
  return rom;
}

void Rom::save(const std::string& path) const { io::write_json_atomic(path, to_json()); }

Rom Rom::load(const std::string& path, const BasisFactory& factory) {
  return from_json(io::read_json_file(path), path, factory);
}

}  // namespace romopt::rom
