#include "romopt/control/gait_library.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "romopt/common/error.h"
#include "romopt/io/json_file.h"
#include "romopt/io/json_values.h"

namespace romopt::control {

namespace {

nlohmann::json columns(const Eigen::MatrixXd& m) {
  nlohmann::json a = nlohmann::json::array();
  for (int k = 0; k < m.cols(); ++k) a.push_back(std::vector<double>(m.col(k).data(), m.col(k).data() + m.rows()));
  return a;
}

/// K columns of `rows` numbers each (rows 0: as many as the first column has).
Eigen::MatrixXd read_columns(const nlohmann::json& j, const std::string& where, int rows = 3) {
  if (!j.is_array() || j.size() < 2) throw InputError(where, "must be an array of at least 2 arrays");
  if (rows == 0) rows = j[0].is_array() ? static_cast<int>(j[0].size()) : 0;
  if (rows < 1) throw InputError(where + "/0", "must be a non-empty array of numbers");
  Eigen::MatrixXd m(rows, static_cast<int>(j.size()));
  for (size_t k = 0; k < j.size(); ++k) {
    const auto& c = j[k];
    if (!c.is_array() || static_cast<int>(c.size()) != rows ||
        !std::all_of(c.begin(), c.end(), [](const auto& x) { return x.is_number(); }))
      throw InputError(where + "/" + std::to_string(k), "must be an array of " + std::to_string(rows) + " numbers");
    for (int d = 0; d < rows; ++d) m(d, static_cast<int>(k)) = c[d].get<double>();
  }
  if (!m.allFinite()) throw InputError(where, "must be finite");
  return m;
}

Eigen::VectorXd read_vector(const nlohmann::json& j, const std::string& where) {
  if (!j.is_array() || j.empty() || !std::all_of(j.begin(), j.end(), [](const auto& x) { return x.is_number(); }))
    throw InputError(where, "must be a non-empty array of numbers");
  const std::vector<double> v = j.get<std::vector<double>>();
  Eigen::VectorXd out = Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<int>(v.size()));
  if (!out.allFinite()) throw InputError(where, "must be finite");
  return out;
}

std::vector<double> as_vector(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

/// Cubic Hermite interpolation of (Y, Ẏ) and (Ẏ, Ÿ) at phase s of a stride of `duration`.
void hermite(const Eigen::MatrixXd& Y, const Eigen::MatrixXd& Yd, const Eigen::MatrixXd& Ydd, double duration,
             double s, Eigen::VectorXd& y_out, Eigen::VectorXd& ydot_out) {
  const int K = static_cast<int>(Y.cols());
  const double h = duration / (K - 1);
  const double t = std::clamp(s, 0.0, 1.0) * duration;
  const int k = std::min(static_cast<int>(t / h), K - 2);
  const double u = std::clamp((t - k * h) / h, 0.0, 1.0);
  const double u2 = u * u, u3 = u2 * u;
  const double h00 = 2 * u3 - 3 * u2 + 1, h10 = u3 - 2 * u2 + u, h01 = -2 * u3 + 3 * u2, h11 = u3 - u2;
  y_out = h00 * Y.col(k) + h10 * h * Yd.col(k) + h01 * Y.col(k + 1) + h11 * h * Yd.col(k + 1);
  ydot_out = h00 * Yd.col(k) + h10 * h * Ydd.col(k) + h01 * Yd.col(k + 1) + h11 * h * Ydd.col(k + 1);
}

}  // namespace

void Gait::sample(double s, Eigen::Vector3d& y_out, Eigen::Vector3d& ydot_out) const {
  Eigen::VectorXd a, b;
  hermite(y, ydot, yddot, duration, s, a, b);
  y_out = a;
  ydot_out = b;
}

void Gait::sample_rom(double s, Eigen::VectorXd& y_out, Eigen::VectorXd& ydot_out) const {
  assert(has_rom_output());
  hermite(rom_y, rom_ydot, rom_yddot, duration, s, y_out, ydot_out);
}

nlohmann::json Gait::to_json() const {
  nlohmann::json j = {{"duration", duration},
                      {"cost", io::number_or_null(cost)},
                      {"y", columns(y)},
                      {"ydot", columns(ydot)},
                      {"yddot", columns(yddot)},
                      {"step", {step.x(), step.y()}}};
  if (has_rom_output()) j["rom"] = {{"y", columns(rom_y)}, {"ydot", columns(rom_ydot)}, {"yddot", columns(rom_yddot)}};
  if (has_touchdown())
    j["touchdown"] = {{"q", as_vector(q_touchdown)}, {"v_minus", as_vector(v_minus)}, {"v_plus", as_vector(v_plus)}};
  return j;
}

Gait Gait::from_json(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) throw InputError(where, "must be an object with duration, y, ydot, yddot, step");
  for (const char* k : {"duration", "y", "ydot", "yddot", "step"})
    if (!j.contains(k)) throw InputError(where + "/" + k, "missing");
  Gait g;
  if (!j["duration"].is_number() || !(j["duration"].get<double>() > 0))
    throw InputError(where + "/duration", "must be a number > 0 (s)");
  g.duration = j["duration"].get<double>();
  g.y = read_columns(j["y"], where + "/y");
  g.ydot = read_columns(j["ydot"], where + "/ydot");
  g.yddot = read_columns(j["yddot"], where + "/yddot");
  if (g.ydot.cols() != g.y.cols() || g.yddot.cols() != g.y.cols())
    throw InputError(where, "y, ydot and yddot must have the same number of knots");
  const auto& st = j["step"];
  if (!st.is_array() || st.size() != 2 || !st[0].is_number() || !st[1].is_number())
    throw InputError(where + "/step", "must be an array of 2 numbers");
  g.step = Eigen::Vector2d(st[0].get<double>(), st[1].get<double>());
  if (!g.step.allFinite()) throw InputError(where + "/step", "must be finite");
  if (j.contains("cost") && j["cost"].is_number()) g.cost = j["cost"].get<double>();
  if (j.contains("rom")) {
    const auto& r = j["rom"];
    const std::string at = where + "/rom";
    if (!r.is_object() || !r.contains("y") || !r.contains("ydot") || !r.contains("yddot"))
      throw InputError(at, "must be an object with y, ydot, yddot");
    g.rom_y = read_columns(r["y"], at + "/y", 0);
    g.rom_ydot = read_columns(r["ydot"], at + "/ydot", static_cast<int>(g.rom_y.rows()));
    g.rom_yddot = read_columns(r["yddot"], at + "/yddot", static_cast<int>(g.rom_y.rows()));
    if (g.rom_y.cols() != g.y.cols() || g.rom_ydot.cols() != g.y.cols() || g.rom_yddot.cols() != g.y.cols())
      throw InputError(at, "must have as many knots as y");
  }
  if (j.contains("touchdown")) {
    const auto& t = j["touchdown"];
    const std::string at = where + "/touchdown";
    if (!t.is_object() || !t.contains("q") || !t.contains("v_minus") || !t.contains("v_plus"))
      throw InputError(at, "must be an object with q, v_minus, v_plus");
    g.q_touchdown = read_vector(t["q"], at + "/q");
    g.v_minus = read_vector(t["v_minus"], at + "/v_minus");
    g.v_plus = read_vector(t["v_plus"], at + "/v_plus");
    if (g.v_minus.size() != g.v_plus.size()) throw InputError(at, "v_minus and v_plus must have the same size");
  }
  return g;
}

double GaitQuery::value(const std::string& parameter) const {
  if (parameter == "stride_length") return stride_length;
  if (parameter == "turning_rate") return turning_rate;
  if (parameter == "ground_incline") return ground_incline;
  if (parameter == "pelvis_height") return pelvis_height;
  return std::numeric_limits<double>::quiet_NaN();
}

const std::vector<std::string>& GaitLibrary::parameters() {
  static const std::vector<std::string> p = {"stride_length", "turning_rate", "ground_incline", "pelvis_height"};
  return p;
}

GaitLibrary::GaitLibrary(std::vector<Axis> axes, std::vector<Gait> gaits, const std::string& where)
    : axes_(std::move(axes)), gaits_(std::move(gaits)) {
  size_t n = 1;
  for (size_t a = 0; a < axes_.size(); ++a) {
    const auto& ax = axes_[a];
    const std::string at = where + "/axes/" + std::to_string(a);
    const auto& known = parameters();
    if (std::find(known.begin(), known.end(), ax.parameter) == known.end())
      throw InputError(at + "/parameter", "unknown task parameter '" + ax.parameter +
                                              "' (known: stride_length, turning_rate, ground_incline, pelvis_height)");
    for (size_t b = 0; b < a; ++b)
      if (axes_[b].parameter == ax.parameter) throw InputError(at + "/parameter", "'" + ax.parameter + "' twice");
    if (ax.values.empty()) throw InputError(at + "/values", "give at least one value");
    for (size_t i = 0; i < ax.values.size(); ++i) {
      if (!std::isfinite(ax.values[i])) throw InputError(at + "/values", "must be finite");
      if (i > 0 && !(ax.values[i] > ax.values[i - 1])) throw InputError(at + "/values", "must be strictly increasing");
    }
    n *= ax.values.size();
  }
  if (gaits_.size() != n)
    throw InputError(where + "/gaits", "has " + std::to_string(gaits_.size()) + " gaits, the axes' grid " +
                                           std::to_string(n));
  for (size_t i = 1; i < gaits_.size(); ++i) {
    if (gaits_[i].knots() != gaits_[0].knots())
      throw InputError(where + "/gaits/" + std::to_string(i), "has a different number of knots than gait 0");
    if (std::abs(gaits_[i].duration - gaits_[0].duration) > 1e-9)
      throw InputError(where + "/gaits/" + std::to_string(i), "has a different duration than gait 0");
  }
}

Gait GaitLibrary::at(const GaitQuery& q) const {
  const int A = static_cast<int>(axes_.size());
  // per axis: the cell's lower index and the weight of its upper corner
  std::vector<int> lo(A, 0);
  std::vector<double> w(A, 0.0);
  std::vector<size_t> stride(A, 1);
  for (int a = A - 2; a >= 0; --a) stride[a] = stride[a + 1] * axes_[a + 1].values.size();
  for (int a = 0; a < A; ++a) {
    const auto& v = axes_[a].values;
    const int n = static_cast<int>(v.size());
    double x = q.value(axes_[a].parameter);
    if (!std::isfinite(x)) x = 0.5 * (v.front() + v.back());
    x = std::clamp(x, v.front(), v.back());
    if (n == 1) continue;
    int i = static_cast<int>(std::upper_bound(v.begin(), v.end(), x) - v.begin()) - 1;
    i = std::clamp(i, 0, n - 2);
    lo[a] = i;
    w[a] = (x - v[i]) / (v[i + 1] - v[i]);
  }
  Gait out = gaits_.front();
  out.y.setZero();
  out.ydot.setZero();
  out.yddot.setZero();
  out.step.setZero();
  out.cost = 0.0;
  const bool rom = std::all_of(gaits_.begin(), gaits_.end(), [&](const Gait& g) {
    return g.has_rom_output() && g.rom_y.rows() == out.rom_y.rows();
  });
  const bool td = std::all_of(gaits_.begin(), gaits_.end(), [&](const Gait& g) {
    return g.has_touchdown() && g.q_touchdown.size() == out.q_touchdown.size() && g.v_minus.size() == out.v_minus.size();
  });
  if (rom) {
    out.rom_y.setZero();
    out.rom_ydot.setZero();
    out.rom_yddot.setZero();
  } else {
    out.rom_y.resize(0, 0), out.rom_ydot.resize(0, 0), out.rom_yddot.resize(0, 0);
  }
  if (td) {
    out.q_touchdown.setZero();
    out.v_minus.setZero();
    out.v_plus.setZero();
  } else {
    out.q_touchdown.resize(0), out.v_minus.resize(0), out.v_plus.resize(0);
  }
  for (int corner = 0; corner < (1 << A); ++corner) {
    double weight = 1.0;
    size_t index = 0;
    for (int a = 0; a < A; ++a) {
      const int up = (corner >> a) & 1;
      if (up && axes_[a].values.size() == 1) {
        weight = 0.0;
        break;
      }
      weight *= up ? w[a] : 1.0 - w[a];
      index += (lo[a] + up) * stride[a];
    }
    if (weight == 0.0) continue;
    const Gait& g = gaits_[index];
    out.y += weight * g.y;
    out.ydot += weight * g.ydot;
    out.yddot += weight * g.yddot;
    out.step += weight * g.step;
    out.cost += weight * g.cost;
    if (rom) {
      out.rom_y += weight * g.rom_y;
      out.rom_ydot += weight * g.rom_ydot;
      out.rom_yddot += weight * g.rom_yddot;
    }
    if (td) {
      out.q_touchdown += weight * g.q_touchdown;
      out.v_minus += weight * g.v_minus;
      out.v_plus += weight * g.v_plus;
    }
  }
  return out;
}

nlohmann::json GaitLibrary::to_json() const {
  nlohmann::json axes = nlohmann::json::array(), gaits = nlohmann::json::array();
  for (const auto& a : axes_) axes.push_back({{"parameter", a.parameter}, {"values", a.values}});
  for (const auto& g : gaits_) gaits.push_back(g.to_json());
  nlohmann::json j = {{"schema", "romopt.gait_library/1"}, {"duration", duration()}, {"knots", knots()},
                      {"axes", axes},       {"gaits", gaits}};
  if (!info.empty()) j["info"] = info;
  return j;
}

GaitLibrary GaitLibrary::from_json(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object() || j.value("schema", "") != "romopt.gait_library/1")
    throw InputError(where + "/schema", "not a gait library (schema romopt.gait_library/1)");
  if (!j.contains("axes") || !j["axes"].is_array()) throw InputError(where + "/axes", "must be an array");
  if (!j.contains("gaits") || !j["gaits"].is_array() || j["gaits"].empty())
    throw InputError(where + "/gaits", "must be a non-empty array");
  std::vector<Axis> axes;
  for (size_t a = 0; a < j["axes"].size(); ++a) {
    const auto& ja = j["axes"][a];
    const std::string at = where + "/axes/" + std::to_string(a);
    if (!ja.is_object() || !ja.contains("parameter") || !ja["parameter"].is_string())
      throw InputError(at + "/parameter", "must be a task parameter's name");
    if (!ja.contains("values") || !ja["values"].is_array() ||
        !std::all_of(ja["values"].begin(), ja["values"].end(), [](const auto& x) { return x.is_number(); }))
      throw InputError(at + "/values", "must be an array of numbers");
    axes.push_back({ja["parameter"].get<std::string>(), ja["values"].get<std::vector<double>>()});
  }
  std::vector<Gait> gaits;
  for (size_t i = 0; i < j["gaits"].size(); ++i)
    gaits.push_back(Gait::from_json(j["gaits"][i], where + "/gaits/" + std::to_string(i)));
  GaitLibrary lib(std::move(axes), std::move(gaits), where);
  if (j.contains("info")) lib.info = j["info"];
  return lib;
}

GaitLibrary GaitLibrary::load(const std::string& path) {
  const nlohmann::json j = io::read_json_file(path);
  if (j.is_object() && j.value("schema", "") == "romopt.rom/1") {
    if (!j.contains("metadata") || !j["metadata"].is_object() || !j["metadata"].contains("gait_library"))
      throw InputError(path + ":/metadata/gait_library",
                       "this ROM file carries no gait library (make one with the gait_library study)");
    return from_json(j["metadata"]["gait_library"], path + ":/metadata/gait_library");
  }
  return from_json(j, path + ":");
}

}  // namespace romopt::control
