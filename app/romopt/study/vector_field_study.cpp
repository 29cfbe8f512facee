#include "romopt/study/vector_field_study.h"

#include <array>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>

#include "romopt/common/error.h"
#include "romopt/io/json_values.h"
#include "romopt/io/plot.h"
#include "romopt/robot/robot.h"
#include "romopt/rom/rom.h"
#include "romopt/trajopt/lip_rom.h"

namespace romopt::study {

namespace internal {
std::string resolve_rom_path(const std::string& name, const experiment::Experiment& exp, const std::string& where) {
  namespace fs = std::filesystem;
  if (fs::exists(name)) return name;
  fs::path p(name);
  if (p.is_relative()) {
    const fs::path q = fs::path(exp.file).parent_path() / p;
    if (fs::exists(q)) return q.string();
  }
  throw InputError(where, "ROM file '" + name + "' not found (neither relative to the working directory nor to the "
                          "experiment's folder)");
}
}  // namespace internal

namespace {

using nlohmann::json;
constexpr double kGravity = 9.80665;  // LipDynamicsBasis' default, the LIP of lip_rom()
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// The dynamics shown: a ROM, or the LIP's closed form.
struct Field {
  std::string source;                    ///< "lip" (closed form), a file, or "lip_rom" (rom: "lip")
  std::shared_ptr<const rom::Rom> rom;   ///< null: the LIP's closed form
  json info() const {
    json j = {{"source", source}};
    if (rom) {
      j["kind"] = "rom";
      j["robot"] = rom->robot;
      j["origin"] = rom->origin;
      j["n_y"] = rom->n_y();
      j["n_theta"] = rom->n_theta();
      j["trainable"] = rom::to_string(rom->trainable());
    } else {
      j["kind"] = "lip_closed_form";
      j["formula"] = "g_x = g*x/z, g_y = g*y/z, g_z = 0 (g = 9.80665)";
    }
    return j;
  }
};

/// Which entries of y are the plotted x, y, z (y: -1 when the ROM has none, a planar one).
struct Coords {
  int x = 0, y = 1, z = 2;
};

/// (g_x, g_y, g_z) at the point (x, y, z) of the plotted coordinates, other entries of y zero and
/// ẏ = `ydot` (of the field's ROM; the LIP's closed form does not depend on ẏ).
Eigen::Vector3d eval(const Field& f, const Coords& c, const Eigen::VectorXd& ydot, double x, double y, double z) {
  if (!f.rom) return {kGravity * x / z, c.y >= 0 ? kGravity * y / z : 0.0, 0.0};
  const rom::Rom& r = *f.rom;
  Eigen::VectorXd yv = Eigen::VectorXd::Zero(r.n_y());
  yv[c.x] = x;
  if (c.y >= 0) yv[c.y] = y;
  yv[c.z] = z;
  const Eigen::VectorXd ydd = r.ydd(yv, ydot, Eigen::VectorXd::Zero(r.n_tau()));
  return {ydd[c.x], c.y >= 0 ? ydd[c.y] : 0.0, ydd[c.z]};
}

constexpr auto num = io::number_or_null;

std::string csv_number(double v) {
  if (!std::isfinite(v)) return "";
  std::ostringstream o;
  o << std::setprecision(10) << v;
  return o.str();
}

/// Per grid row (z), the x where g_x crosses zero (linear interpolation; the first crossing), or
/// null where it does not.
json zero_crossings(const std::vector<std::vector<Eigen::Vector3d>>& g, const std::vector<double>& xs) {
  json out = json::array();
  for (const auto& row : g) {
    json v = nullptr;
    for (std::size_t i = 0; i + 1 < row.size(); ++i) {
      const double a = row[i].x(), b = row[i + 1].x();
      if (a == 0.0) { v = xs[i]; break; }
      if ((a < 0) != (b < 0) && std::isfinite(a) && std::isfinite(b)) {
        v = xs[i] + (xs[i + 1] - xs[i]) * a / (a - b);
        break;
      }
    }
    out.push_back(v);
  }
  return out;
}

json grid_json(const std::vector<std::vector<Eigen::Vector3d>>& g) {
  json gx = json::array(), gy = json::array(), gz = json::array(), m = json::array();
  double max_m = 0, sum_m = 0;
  int n_m = 0;
  for (const auto& row : g) {
    json rx = json::array(), ry = json::array(), rz = json::array(), rm = json::array();
    for (const auto& v : row) {
      rx.push_back(num(v.x()));
      ry.push_back(num(v.y()));
      rz.push_back(num(v.z()));
      rm.push_back(num(v.norm()));
      if (std::isfinite(v.norm())) {
        max_m = std::max(max_m, v.norm());
        sum_m += v.norm();
        ++n_m;
      }
    }
    gx.push_back(rx);
    gy.push_back(ry);
    gz.push_back(rz);
    m.push_back(rm);
  }
  return {{"gx", gx}, {"gy", gy}, {"gz", gz}, {"magnitude", m}, {"max_magnitude", max_m},
          {"mean_magnitude", n_m ? json(sum_m / n_m) : json(nullptr)}};
}

std::vector<double> linspace(double a, double b, int n) {
  std::vector<double> v(n);
  for (int i = 0; i < n; ++i) v[i] = n == 1 ? a : a + (b - a) * i / (n - 1);
  return v;
}

std::array<double, 2> range(const json& j, const std::string& at) {
  if (!j.is_array() || j.size() != 2 || !j[0].is_number() || !j[1].is_number() || j[0].get<double>() >= j[1].get<double>())
    throw InputError(at, "must be [lo, hi] with lo < hi");
  return {j[0].get<double>(), j[1].get<double>()};
}

/// The settings as the run uses them: read and checked before anything is evaluated.
struct VectorFieldInput {
  Field main;
  std::optional<Field> other;
  Coords c;
  Eigen::VectorXd ydot;
  std::vector<double> xs, zs, ys;
};

VectorFieldInput read_vector_field(const experiment::Experiment& exp) {
  const std::string at = exp.file + ":/settings";
  const json& st = exp.settings;
  VectorFieldInput in;
  std::shared_ptr<const robot::Robot> robot;
  auto need_robot = [&](const std::string& where) {
    if (!robot) {
      if (!exp.has("robot")) throw InputError(where, "\"lip\" needs a robot section (the robot whose LIP ROM to build)");
      robot = exp.create<robot::Robot>("robot");
    }
  };
  Field& main = in.main;
  const std::string rom_name = st["rom"].get<std::string>();
  if (rom_name == "lip") {
    need_robot(at + "/rom");
    main = {"lip_rom", std::make_shared<const rom::Rom>(trajopt::lip_rom(
                           *robot, trajopt::LipRomConfig::from_json(st["lip"], at + "/lip")))};
  } else {
    const std::string p = internal::resolve_rom_path(rom_name, exp, at + "/rom");
    main = {p, std::make_shared<const rom::Rom>(rom::Rom::load(p))};
  }
  const rom::Rom& r = *main.rom;
  if (exp.has("robot") && !r.robot.empty()) {
    need_robot(at + "/rom");
    if (r.robot != robot->spec().name)
      throw InputError(at + "/rom", "this ROM is for robot '" + r.robot + "', the robot section's is '" +
                                        robot->spec().name + "'");
  }
  std::optional<Field>& other = in.other;
  const std::string cmp = st["compare"].get<std::string>();
  if (cmp == "lip") other = Field{"lip", nullptr};
  else if (cmp != "none") {
    const std::string p = internal::resolve_rom_path(cmp, exp, at + "/compare");
    other = Field{p, std::make_shared<const rom::Rom>(rom::Rom::load(p))};
  }

  // coordinates
  Coords& c = in.c;
  const json& cj = st["coordinates"];
  if (cj.empty()) {
    if (r.n_y() == 3) c = {0, 1, 2};
    else if (r.n_y() == 2) c = {0, -1, 1};
    else throw InputError(at + "/coordinates", "the ROM has n_y = " + std::to_string(r.n_y()) +
                                                   ": name the plotted coordinates [ix, iy, iz] (iy = -1: none)");
  } else {
    if (cj.size() != 3) throw InputError(at + "/coordinates", "must be [ix, iy, iz]");
    int v[3];
    for (int i = 0; i < 3; ++i) {
      if (!cj[i].is_number_integer()) throw InputError(at + "/coordinates/" + std::to_string(i), "must be an integer");
      v[i] = cj[i].get<int>();
    }
    c = {v[0], v[1], v[2]};
  }
  auto check_coords = [&](const rom::Rom& m, const std::string& where) {
    const int n = m.n_y();
    if (c.x < 0 || c.x >= n || c.z < 0 || c.z >= n || c.y < -1 || c.y >= n || c.x == c.z || c.x == c.y || c.z == c.y)
      throw InputError(where, "the coordinates [" + std::to_string(c.x) + ", " + std::to_string(c.y) + ", " +
                                  std::to_string(c.z) + "] are not distinct indices of this ROM's y (n_y = " +
                                  std::to_string(n) + ")");
  };
  check_coords(r, at + "/coordinates");
  if (other && other->rom) check_coords(*other->rom, at + "/compare");

  Eigen::VectorXd& ydot = in.ydot;
  ydot = Eigen::VectorXd::Zero(r.n_y());
  const json& yd = st["ydot"];
  if (!yd.empty()) {
    if (static_cast<int>(yd.size()) != r.n_y()) throw InputError(at + "/ydot", "must have n_y = " + std::to_string(r.n_y()) + " values");
    for (int i = 0; i < r.n_y(); ++i) {
      if (!yd[i].is_number()) throw InputError(at + "/ydot/" + std::to_string(i), "must be a number");
      ydot[i] = yd[i].get<double>();
    }
  }
  if (other && other->rom && other->rom->n_y() != r.n_y())
    throw InputError(at + "/compare", "the compared ROM has another n_y (" + std::to_string(other->rom->n_y()) + ")");
  const auto xr = range(st["x_range"], at + "/x_range");
  const auto zr = range(st["z_range"], at + "/z_range");
  const json& gj = st["grid"];
  if (!gj.is_array() || gj.size() != 2 || !gj[0].is_number_integer() || !gj[1].is_number_integer() ||
      gj[0].get<int>() < 2 || gj[1].get<int>() < 2 || gj[0].get<int>() * gj[1].get<int>() > 1000000)
    throw InputError(at + "/grid", "must be [nx, nz], integers >= 2 (at most 10^6 points)");
  in.xs = linspace(xr[0], xr[1], gj[0].get<int>());
  in.zs = linspace(zr[0], zr[1], gj[1].get<int>());
  std::vector<double>& ys = in.ys;
  if (c.y < 0) ys = {0.0};
  else {
    if (!st["y"].is_array() || st["y"].empty()) throw InputError(at + "/y", "give at least one slice");
    for (std::size_t i = 0; i < st["y"].size(); ++i) {
      if (!st["y"][i].is_number()) throw InputError(at + "/y/" + std::to_string(i), "must be a number");
      ys.push_back(st["y"][i].get<double>());
    }
  }
  return in;
}

}  // namespace

StudySpec vector_field_study() {
  using plugin::OptionType;
  StudySpec s;
  s.name = "vector_field";
  s.description = "the ROM dynamics g over x-z slices of the ROM coordinates at chosen y (paper Figs. 10-11), beside the LIP";
  s.sections = {{"robot", "robot", false, "the robot of a \"lip\" ROM (needed only for rom: \"lip\")"}};
  s.settings = {
      {"rom", OptionType::kString, nullptr, "a ROM file, or \"lip\" (lip_rom() for the robot section's robot, bases `lip`)"},
      {"lip", OptionType::kObject, json::object(),
       "bases of a \"lip\" ROM: {\"embedding_order\", \"dynamics_order\", \"trainable\"} (g is the LIP's regardless)"},
      {"compare", OptionType::kString, "lip",
       "the field shown beside it: \"lip\" (closed form g*(x/z, y/z, 0)), \"none\", or a ROM file"},
      {"y", OptionType::kArray, json::array({0.0}), "the slices: values of the y coordinate [m] (ignored for planar ROMs)"},
      {"x_range", OptionType::kArray, json::array({-0.3, 0.3}), "[lo, hi] of the x coordinate [m]"},
      {"z_range", OptionType::kArray, json::array({0.6, 1.0}), "[lo, hi] of the z coordinate [m] (must stay > 0 for the LIP)"},
      {"grid", OptionType::kArray, json::array({21, 21}), "[nx, nz] grid points"},
      {"ydot", OptionType::kArray, json::array(), "ẏ at which g is evaluated (n_y values; empty: 0)"},
      {"coordinates", OptionType::kArray, json::array(),
       "indices [ix, iy, iz] of the plotted x, y, z in the ROM's y (iy = -1: none); empty: [0, 1, 2] for n_y = 3, "
       "[0, -1, 1] for n_y = 2 (the CoM relative to the stance foot, lip_rom's order)"},
      {"plot", OptionType::kBool, true, "draw vector_field.png and vector_field_magnitude.png"},
  };
  s.check = [](const experiment::Experiment& exp) { (void)read_vector_field(exp); };
  s.run = [](const experiment::Experiment& exp, io::ResultDir& out, const RunContext& ctx) -> int {
    const json& st = exp.settings;
    const VectorFieldInput in = read_vector_field(exp);
    const Field& main = in.main;
    const std::optional<Field>& other = in.other;
    const Coords& c = in.c;
    const Eigen::VectorXd& ydot = in.ydot;
    const std::vector<double>&xs = in.xs, &zs = in.zs, &ys = in.ys;

    std::ostringstream csv;
    csv << "slice,y,x,z,rom_gx,rom_gy,rom_gz,compare_gx,compare_gy,compare_gz,difference_gx,difference_gy,difference_gz\n";
    json slices = json::array();
    for (std::size_t k = 0; k < ys.size(); ++k) {
      std::vector<std::vector<Eigen::Vector3d>> gm(zs.size()), go(zs.size()), gd(zs.size());
      for (std::size_t j = 0; j < zs.size(); ++j)
        for (std::size_t i = 0; i < xs.size(); ++i) {
          const Eigen::Vector3d a = eval(main, c, ydot, xs[i], ys[k], zs[j]);
          const Eigen::Vector3d b = other ? eval(*other, c, ydot, xs[i], ys[k], zs[j]) : Eigen::Vector3d::Constant(kNaN);
          gm[j].push_back(a);
          go[j].push_back(b);
          gd[j].push_back(a - b);
          csv << k << "," << csv_number(ys[k]) << "," << csv_number(xs[i]) << "," << csv_number(zs[j]);
          for (const Eigen::Vector3d* v : {&a, &b})
            for (int d = 0; d < 3; ++d) csv << "," << csv_number((*v)[d]);
          for (int d = 0; d < 3; ++d) csv << "," << csv_number(a[d] - b[d]);
          csv << "\n";
        }
      json sl = {{"y", c.y < 0 ? json(nullptr) : json(ys[k])}, {"rom", grid_json(gm)}};
      sl["rom"]["zero_gx_x"] = zero_crossings(gm, xs);
      if (other) {
        sl["compare"] = grid_json(go);
        sl["compare"]["zero_gx_x"] = zero_crossings(go, xs);
        json d = grid_json(gd);
        sl["difference"] = {{"gx", d["gx"]}, {"gy", d["gy"]}, {"gz", d["gz"]}, {"max_norm", d["max_magnitude"]}};
      }
      slices.push_back(sl);
    }
    out.write_text("vector_field.csv", csv.str());
    out.write_json("result.json", {{"schema", "romopt.vector_field/1"},
                                   {"rom", main.info()},
                                   {"compare", other ? other->info() : json(nullptr)},
                                   {"coordinates", {{"x", c.x}, {"y", c.y}, {"z", c.z}}},
                                   {"ydot", std::vector<double>(ydot.data(), ydot.data() + ydot.size())},
                                   {"x", xs},
                                   {"z", zs},
                                   {"grid_layout", "g*[iz][ix]: rows along z, columns along x"},
                                   {"slices", slices}});
    if (st["plot"].get<bool>())
      io::run_plot("vector_field.py", {out.path("result.json"), out.path("vector_field.png"), out.path("vector_field_magnitude.png")});
    if (!ctx.quiet) std::cerr << "vector_field: " << ys.size() << " slice(s) of " << xs.size() << " x " << zs.size() << " points\n";
    return 0;
  };
  return s;
}

}  // namespace romopt::study
