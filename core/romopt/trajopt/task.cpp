#include "romopt/trajopt/task.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "romopt/common/error.h"
#include "romopt/common/physical_range.h"

namespace romopt::trajopt {

const std::array<const char*, Task::kNumParameters>& Task::parameter_names() {
  static const std::array<const char*, kNumParameters> n = {"stride_length", "pelvis_height", "ground_incline",
                                                            "turning_rate", "duration"};
  return n;
}

double Task::parameter(int i) const {
  switch (i) {
    case 0: return stride_length;
    case 1: return pelvis_height;
    case 2: return ground_incline;
    case 3: return turning_rate;
    default: return duration;
  }
}

void Task::set_parameter(int i, double value) {
  switch (i) {
    case 0: stride_length = value; break;
    case 1: pelvis_height = value; break;
    case 2: ground_incline = value; break;
    case 3: turning_rate = value; break;
    default: duration = value; break;
  }
}

nlohmann::json Task::to_json() const {
  nlohmann::json j;
  for (int i = 0; i < kNumParameters; ++i) {
    const double v = parameter(i);
    j[parameter_names()[i]] = std::isnan(v) ? nlohmann::json(nullptr) : nlohmann::json(v);
  }
  return j;
}

namespace {

/// The physical range of task parameter i.
const PhysicalRange& parameter_range(int i) {
  static const PhysicalRange r[Task::kNumParameters] = {physical_range::kStrideLength, physical_range::kPelvisHeight,
                                                       physical_range::kGroundIncline, physical_range::kTurningRate,
                                                       physical_range::kStrideDuration};
  return r[i];
}

void check_task(const Task& t, const std::string& where) {
  std::vector<Issue> issues;
  for (int i = 0; i < Task::kNumParameters; ++i)
    if (const std::string why = Task::parameter_issue(i, t.parameter(i)); !why.empty())
      issues.push_back({where + "/" + Task::parameter_names()[i], why});
  if (!issues.empty()) throw InputError(issues);
}

int parameter_index(const std::string& key) {
  const auto& n = Task::parameter_names();
  for (int i = 0; i < Task::kNumParameters; ++i)
    if (key == n[i]) return i;
  return -1;
}

std::string known_parameters() {
  std::string s;
  for (const char* n : Task::parameter_names()) {
    if (!s.empty()) s += ", ";
    s += n;
  }
  return s;
}

}  // namespace

std::string Task::parameter_issue(int i, double v) {
  if (i == 1 && std::isnan(v)) return "";
  if (parameter_range(i).contains(v)) return "";
  return parameter_range(i).describe() + (i == 1 ? ", or null for free" : "");
}

Task Task::from_json(const nlohmann::json& j, const std::string& where, const Task& defaults) {
  if (!j.is_object()) throw InputError(where, "a task must be an object with keys " + known_parameters());
  Task t = defaults;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const int i = parameter_index(it.key());
    if (i < 0) throw InputError(where + "/" + it.key(), "unknown task parameter (known: " + known_parameters() + ")");
    if (it->is_null() && i == 1) {
      t.pelvis_height = std::numeric_limits<double>::quiet_NaN();
    } else if (it->is_number()) {
      t.set_parameter(i, it->get<double>());
    } else {
      throw InputError(where + "/" + it.key(), "must be a number");
    }
  }
  check_task(t, where);
  return t;
}

TaskDistribution TaskDistribution::from_json(const nlohmann::json& j, const std::string& where,
                                             const Task& defaults) {
  if (!j.is_object()) throw InputError(where, "a task distribution must be an object with keys " + known_parameters());
  TaskDistribution d;
  for (int i = 0; i < Task::kNumParameters; ++i) d.params_[i].value = defaults.parameter(i);
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string at = where + "/" + it.key();
    const int i = parameter_index(it.key());
    if (i < 0) throw InputError(at, "unknown task parameter (known: " + known_parameters() + ")");
    Parameter& p = d.params_[i];
    const auto& v = *it;
    if (v.is_number() || (v.is_null() && i == 1)) {
      p.kind = Kind::kFixed;
      p.value = v.is_null() ? std::numeric_limits<double>::quiet_NaN() : v.get<double>();
    } else if (v.is_object() && v.contains("uniform") && (v.size() == 1 || (v.size() == 2 && v.contains("cells")))) {
      const auto& u = v["uniform"];
      if (!u.is_array() || u.size() != 2 || !u[0].is_number() || !u[1].is_number() || u[0].get<double>() > u[1].get<double>())
        throw InputError(at + "/uniform", "must be [lo, hi] with lo ≤ hi");
      p.kind = Kind::kUniform;
      p.lo = u[0].get<double>();
      p.hi = u[1].get<double>();
      for (int k = 0; k < 2; ++k)
        if (const std::string why = Task::parameter_issue(i, u[k].get<double>()); !why.empty())
          throw InputError(at + "/uniform/" + std::to_string(k), why);
      p.value = 0.5 * (p.lo + p.hi);
      if (v.contains("cells")) {
        const auto& c = v["cells"];
        if (!c.is_number_integer() || c.get<long>() < 1 || c.get<long>() > 1000)
          throw InputError(at + "/cells", "must be an integer in [1, 1000] (equal cells of [lo, hi] for stratified sampling)");
        p.cells = c.get<int>();
      }
    } else if (v.is_object() && v.size() == 1 && v.contains("grid")) {
      const auto& g = v["grid"];
      if (!g.is_array() || g.empty()) throw InputError(at + "/grid", "must be a non-empty array of numbers");
      for (size_t k = 0; k < g.size(); ++k) {
        if (!g[k].is_number()) throw InputError(at + "/grid/" + std::to_string(k), "must be a number");
        if (const std::string why = Task::parameter_issue(i, g[k].get<double>()); !why.empty())
          throw InputError(at + "/grid/" + std::to_string(k), why);
        p.grid.push_back(g[k].get<double>());
      }
      p.kind = Kind::kGrid;
      p.value = p.grid[p.grid.size() / 2];
    } else {
      throw InputError(at, "must be a number, {\"uniform\": [lo, hi]} (optionally with \"cells\": k) or {\"grid\": [values...]}");
    }
  }
  check_task(d.center(), where);
  return d;
}

int TaskDistribution::strata() const {
  int n = 1;
  for (const Parameter& p : params_)
    if (p.kind == Kind::kUniform) n *= p.cells;
  return n;
}

Task TaskDistribution::sample(std::mt19937_64& rng, int stratum) const {
  if (stratum < 0 || stratum >= strata())
    throw std::out_of_range("TaskDistribution::sample: stratum " + std::to_string(stratum) + " of " +
                            std::to_string(strata()));
  Task t;
  int rest = stratum;  // mixed radix over the uniform parameters' cells, first parameter fastest
  for (int i = 0; i < Task::kNumParameters; ++i) {
    const Parameter& p = params_[i];
    switch (p.kind) {
      case Kind::kFixed: t.set_parameter(i, p.value); break;
      case Kind::kUniform: {
        // Portable (not std::uniform_real_distribution, whose algorithm is implementation-defined).
        const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
        const int cell = rest % p.cells;
        rest /= p.cells;
        // cells == 1: lo + u·(hi − lo), the unstratified draw, bit for bit
        const double f = p.cells == 1 ? u : (cell + u) / p.cells;
        t.set_parameter(i, p.lo + f * (p.hi - p.lo));
        break;
      }
      case Kind::kGrid: t.set_parameter(i, p.grid[rng() % p.grid.size()]); break;
    }
  }
  return t;
}

Task TaskDistribution::center() const {
  Task t;
  for (int i = 0; i < Task::kNumParameters; ++i) t.set_parameter(i, params_[i].value);
  return t;
}

std::vector<Task> TaskDistribution::grid() const {
  std::vector<Task> out = {center()};
  for (int i = 0; i < Task::kNumParameters; ++i) {
    if (params_[i].kind != Kind::kGrid) continue;
    std::vector<Task> next;
    for (const Task& t : out)
      for (double g : params_[i].grid) {
        Task c = t;
        c.set_parameter(i, g);
        next.push_back(c);
      }
    out = std::move(next);
  }
  return out;
}

nlohmann::json TaskDistribution::to_json() const {
  nlohmann::json j;
  for (int i = 0; i < Task::kNumParameters; ++i) {
    const Parameter& p = params_[i];
    const char* n = Task::parameter_names()[i];
    switch (p.kind) {
      case Kind::kFixed: j[n] = std::isnan(p.value) ? nlohmann::json(nullptr) : nlohmann::json(p.value); break;
      case Kind::kUniform:
        j[n] = {{"uniform", {p.lo, p.hi}}};
        if (p.cells > 1) j[n]["cells"] = p.cells;
        break;
      case Kind::kGrid: j[n] = {{"grid", p.grid}}; break;
    }
  }
  return j;
}

}  // namespace romopt::trajopt
