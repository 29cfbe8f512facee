// romopt inspect robot NAME [--options JSON] [--json]
// romopt inspect dynamics --robot NAME --state FILE [--options JSON] [--json]
//
// `robot`: dimensions, joints (name, type, limits), actuators, contact points, loop closures,
// total mass. `dynamics`: at the state in FILE ({"q": [...], "v": [...], optional "u", "lambda"})
// prints JSON: M (nv × nv, row-major nested arrays), bias h(q, v) with M v̇ + h = B u + Jᵀ λ, com,
// each contact point's position and Jacobian (3 × nv, world-aligned), each loop-closure residual,
// and with u (and lambda: every contact point's world force rows, then the loop closures) the
// acceleration v̇.
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "command.h"
#include "romopt/common/error.h"
#include "romopt/multibody/multibody.h"
#include "romopt/plugin/registry.h"
#include "romopt/robot/robot.h"

namespace {

using nlohmann::json;
namespace mb = romopt::multibody;
using romopt::InputError;

json to_json(const Eigen::VectorXd& v) {
  json a = json::array();
  for (int i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

json to_json(const Eigen::MatrixXd& m) {
  json a = json::array();
  for (int i = 0; i < m.rows(); ++i) a.push_back(to_json(Eigen::VectorXd(m.row(i).transpose())));
  return a;
}

std::shared_ptr<romopt::robot::Robot> load_robot(const std::string& name, const std::optional<std::string>& options) {
  json opts = json::object();
  if (options) {
    try {
      opts = json::parse(*options);
    } catch (const json::parse_error& e) {
      throw InputError("--options", std::string("not valid JSON: ") + e.what());
    }
    if (!opts.is_object()) throw InputError("--options", "expected a JSON object, e.g. '{\"torque_limits\": \"motor\"}'");
  }
  return romopt::plugin::Registry::global().create<romopt::robot::Robot>(name, opts, "robot '" + name + "'");
}

std::string fmt_limit(double x) {
  if (!std::isfinite(x)) return x > 0 ? "inf" : "-inf";
  std::ostringstream os;
  os << x;
  return os.str();
}

int inspect_robot(const romopt::cli::Args& args) {
  const std::string name = args.require(1, "robot name (romopt plugins --kind robot lists them)");
  if (args.positional().size() > 2) throw InputError("inspect robot", "unexpected argument '" + args.positional()[2] + "'");
  const auto robot = load_robot(name, args.value("options"));
  const auto& s = robot->spec();
  if (args.flag("json")) {
    std::cout << std::setprecision(17) << s.summary().dump(2) << "\n";
    return 0;
  }
  std::cout << "robot " << s.name << " — " << s.description << "\n"
            << "  base " << romopt::robot::to_string(s.base_type) << " (" << s.base_link << "), nq " << s.nq << ", nv "
            << s.nv << ", nu " << s.nu << ", total mass " << s.total_mass() << " kg\n"
            << "  joints (q index, v index, type, limits [rad or m], damping, armature):\n";
  for (const auto& j : s.joints)
    std::cout << "    " << std::left << std::setw(20) << j.name << std::right << " q" << j.q_index << " v" << j.v_index
              << "  " << j.type << "  [" << fmt_limit(j.lower) << ", " << fmt_limit(j.upper) << "]  damping "
              << j.damping << "  armature " << j.armature << "\n";
  std::cout << "  actuators (joint, gear, rotor inertia, torque limit at the joint):\n";
  for (const auto& a : s.actuators)
    std::cout << "    " << std::left << std::setw(22) << a.name << std::right << " " << a.joint << "  gear "
              << a.gear_ratio << "  rotor " << a.rotor_inertia << " kg·m²  limit " << fmt_limit(a.torque_limit)
              << " N·m\n";
  std::cout << "  contact points (foot, frame, point in frame):\n";
  for (const auto& f : s.feet)
    for (const auto& p : f.points)
      std::cout << "    " << std::left << std::setw(18) << p.name << std::right << " " << f.name << "  " << p.frame
                << "  (" << p.point.x() << ", " << p.point.y() << ", " << p.point.z() << ")\n";
  std::cout << "  loop closures:" << (s.loop_closures.empty() ? " none" : "") << "\n";
  for (const auto& l : s.loop_closures)
    std::cout << "    " << l.name << ": |" << l.frame_a << "(" << l.point_a.transpose() << ") - " << l.frame_b << "("
              << l.point_b.transpose() << ")| = " << l.distance << " m\n";
  std::cout << "  friction coefficient " << s.friction_coefficient << "\n";
  return 0;
}

Eigen::VectorXd read_vector(const json& state, const std::string& file, const std::string& key, int n,
                            bool required, bool* present = nullptr) {
  if (present) *present = false;
  if (!state.contains(key)) {
    if (required) throw InputError(file + ":/" + key, "required field is missing (" + std::to_string(n) + " numbers)");
    return {};
  }
  const json& a = state[key];
  if (!a.is_array())
    throw InputError(file + ":/" + key, "expected an array of " + std::to_string(n) + " numbers, got " + a.dump());
  if (static_cast<int>(a.size()) != n)
    throw InputError(file + ":/" + key, "expected " + std::to_string(n) + " numbers, got " + std::to_string(a.size()));
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) {
    if (!a[i].is_number() || !std::isfinite(a[i].get<double>()))
      throw InputError(file + ":/" + key + "/" + std::to_string(i),
                       "expected a finite number, got " + a[i].dump() + " (NaN and infinity are not allowed)");
    v[i] = a[i].get<double>();
  }
  if (present) *present = true;
  return v;
}

int inspect_dynamics(const romopt::cli::Args& args) {
  if (args.positional().size() > 1) throw InputError("inspect dynamics", "unexpected argument '" + args.positional()[1] + "'");
  const auto name = args.value("robot");
  if (!name) throw InputError("--robot", "required (the robot plugin's name)");
  const auto file = args.value("state");
  if (!file) throw InputError("--state", "required (a JSON file with q and v)");
  const auto robot = load_robot(*name, args.value("options"));
  const auto& s = robot->spec();
  const auto& m = robot->model();

  std::ifstream in(*file);
  if (!in) throw InputError(*file, "cannot read the state file");
  json state;
  try {
    state = json::parse(in);
  } catch (const json::parse_error& e) {
    throw InputError(*file, std::string("not valid JSON: ") + e.what());
  }
  if (!state.is_object()) throw InputError(*file, "expected a JSON object with q and v");
  for (auto it = state.begin(); it != state.end(); ++it)
    if (it.key() != "q" && it.key() != "v" && it.key() != "u" && it.key() != "lambda")
      throw InputError(*file + ":/" + it.key(), "unknown field (known: q, v, u, lambda)");
  const Eigen::VectorXd q = read_vector(state, *file, "q", s.nq, true);
  const Eigen::VectorXd v = read_vector(state, *file, "v", s.nv, true);
  if (s.base_type == romopt::robot::BaseType::kFloating && std::abs(q.segment<4>(3).norm() - 1.0) > 1e-6)
    throw InputError(*file + ":/q", "the base quaternion q[3..6] (qx qy qz qw) must have unit norm");
  bool has_u = false, has_lambda = false;
  const Eigen::VectorXd u = read_vector(state, *file, "u", s.nu, false, &has_u);

  std::vector<int> all_feet;
  for (size_t f = 0; f < s.feet.size(); ++f) all_feet.push_back(static_cast<int>(f));
  const mb::ConstraintSet set = robot->contact_constraints(all_feet, true);
  mb::ConstraintData<double> cd(m, set);
  const Eigen::VectorXd lambda = read_vector(state, *file, "lambda", cd.m, false, &has_lambda);
  if (has_lambda && !has_u) throw InputError(*file + ":/u", "lambda was given without u");

  mb::Data<double> data(m);
  const Eigen::MatrixXd M = mb::crba<double>(m, data, q);
  const Eigen::VectorXd h = mb::bias<double>(m, data, q, v);
  mb::computeConstraints<double>(m, data, set, cd, q, v);
  const Eigen::Vector3d com = mb::centerOfMass<double>(m, data);

  json out;
  out["robot"] = s.name;
  out["nq"] = s.nq;
  out["nv"] = s.nv;
  out["nu"] = s.nu;
  out["q"] = to_json(q);
  out["v"] = to_json(v);
  out["M"] = to_json(M);
  out["bias"] = to_json(h);
  out["com"] = to_json(Eigen::VectorXd(com));
  json cps = json::array();
  Eigen::Matrix3Xd J(3, s.nv);
  for (const auto& p : s.contact_points()) {
    const int fid = m.frameId(p.frame);
    mb::pointJacobian<double>(m, data, fid, p.point, J);
    cps.push_back({{"name", p.name},
                   {"foot", s.feet[p.foot].name},
                   {"frame", p.frame},
                   {"point", to_json(Eigen::VectorXd(p.point))},
                   {"position", to_json(Eigen::VectorXd(mb::pointPosition<double>(m, data, fid, p.point)))},
                   {"jacobian", to_json(Eigen::MatrixXd(J))}});
  }
  out["contact_points"] = cps;
  json lcs = json::array();
  const int nc = cd.m - static_cast<int>(set.distances.size());
  for (size_t i = 0; i < s.loop_closures.size(); ++i)
    lcs.push_back({{"name", s.loop_closures[i].name}, {"residual", cd.phi[nc + static_cast<int>(i)]}});
  out["loop_closures"] = lcs;
  if (has_u) {
    Eigen::VectorXd tau = s.B * u;
    if (has_lambda) tau += cd.J.transpose() * lambda;
    const Eigen::VectorXd vdot = M.llt().solve(tau - h);
    out["u"] = to_json(u);
    if (has_lambda) out["lambda"] = to_json(lambda);
    out["vdot"] = to_json(vdot);
  }
  std::cout << std::setprecision(17) << out.dump(args.flag("json") ? -1 : 2) << "\n";
  return 0;
}

}  // namespace

int cmd_inspect(int argc, char** argv) {
  romopt::cli::Args args(argc, argv, {"robot", "state", "options"}, {"json"});
  const std::string what = args.require(0, "what to inspect: robot or dynamics");
  if (what == "robot") return inspect_robot(args);
  if (what == "dynamics") return inspect_dynamics(args);
  throw InputError("inspect", "unknown subject '" + what + "' (robot or dynamics)");
}

ROMOPT_CLI_COMMAND("inspect", "show a robot model, or its dynamics at a state",
                   "usage: romopt inspect robot NAME [--options JSON] [--json]\n"
                   "       romopt inspect dynamics --robot NAME --state FILE [--options JSON] [--json]\n\n"
                   "robot: dimensions, joints (name, type, limits), actuators, contact points, loop closures,\n"
                   "  total mass.\n"
                   "dynamics: FILE is JSON {\"q\": [nq], \"v\": [nv], \"u\": [nu] (optional), \"lambda\": [m]\n"
                   "  (optional: 3 rows per contact point (x, z for planar robots), then one per loop closure)};\n"
                   "  prints JSON: M (nv x nv rows), bias h (M vdot + h = B u + J^T lambda), com, each contact\n"
                   "  point's position and 3 x nv Jacobian, each loop-closure residual, and vdot when u is given.\n"
                   "  --json prints it on one line. Bad sizes or NaN in FILE: error naming the field, exit 2.\n"
                   "--options: the robot plugin's options as a JSON object, e.g. '{\"torque_limits\": \"motor\"}'\n",
                   cmd_inspect)
