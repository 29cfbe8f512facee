// Simulator plugin `mujoco`: MuJoCo 2.2 (headless), the MJCF generated from the robot's parsed
// spec and multibody model (see mujoco_mjcf.h, mujoco_simulator.h and docs/sims.md).
#include <memory>

#include "mujoco_simulator.h"
#include "romopt/plugin/abi.h"
#include "romopt/plugin/registrar.h"

namespace {

using romopt::plugin::OptionType;
using romopt::sim::mujoco_internal::MujocoOptions;

MujocoOptions from_options(const romopt::plugin::Options& o) {
  MujocoOptions m;
  m.time_step = o.get<double>("time_step");
  m.integrator = o.get<std::string>("integrator");
  m.solver = o.get<std::string>("solver");
  m.solver_iterations = o.get<int>("solver_iterations");
  m.tolerance = o.get<double>("tolerance");
  m.cone = o.get<std::string>("cone");
  m.impratio = o.get<double>("impratio");
  m.noslip_iterations = o.get<int>("noslip_iterations");
  m.friction = o.get<double>("friction");
  m.contact_solref = o.get<std::vector<double>>("contact_solref");
  m.contact_solimp = o.get<std::vector<double>>("contact_solimp");
  m.equality_solref = o.get<std::vector<double>>("equality_solref");
  m.equality_solimp = o.get<std::vector<double>>("equality_solimp");
  m.contact_radius = o.get<double>("contact_radius");
  m.joint_limits = o.get<bool>("joint_limits");
  m.armature = o.get<bool>("armature");
  m.damping = o.get<bool>("damping");
  m.warm_start = o.get<bool>("warm_start");
  return m;
}

void check_solref(const nlohmann::json& o, const char* key, double dt, std::vector<romopt::Issue>& issues) {
  const std::string p = std::string("/") + key;
  const auto& a = o.at(key);
  if (!a.is_array() || a.size() != 2 || !a[0].is_number() || !a[1].is_number()) {
    issues.push_back({p, "must be [time constant s, damping ratio]"});
    return;
  }
  const double tc = a[0].get<double>(), zeta = a[1].get<double>();
  // (MuJoCo itself raises a time constant below 2 time steps to 2 time steps)
  (void)dt;
  if (!(tc > 0.0)) issues.push_back({p + "/0", "time constant must be > 0 s (below 2 time steps MuJoCo uses 2 time steps)"});
  if (!(zeta > 0.0)) issues.push_back({p + "/1", "damping ratio must be > 0"});
}

void check_solimp(const nlohmann::json& o, const char* key, std::vector<romopt::Issue>& issues) {
  const std::string p = std::string("/") + key;
  const auto& a = o.at(key);
  if (!a.is_array() || a.size() != 5) {
    issues.push_back({p, "must be [dmin, dmax, width m, midpoint, power] (5 numbers)"});
    return;
  }
  for (const auto& x : a)
    if (!x.is_number()) {
      issues.push_back({p, "must hold numbers"});
      return;
    }
  const double d0 = a[0].get<double>(), d1 = a[1].get<double>(), width = a[2].get<double>();
  const double mid = a[3].get<double>(), power = a[4].get<double>();
  if (!(d0 > 0.0 && d0 < 1.0 && d1 > 0.0 && d1 < 1.0)) issues.push_back({p, "dmin and dmax must be within (0, 1)"});
  if (!(width >= 0.0)) issues.push_back({p + "/2", "width must be >= 0"});
  if (!(mid > 0.0 && mid < 1.0)) issues.push_back({p + "/3", "midpoint must be within (0, 1)"});
  if (!(power >= 1.0)) issues.push_back({p + "/4", "power must be >= 1"});
}

void register_mujoco(romopt::plugin::Registrar& r) {
  const MujocoOptions d;
  r.add<romopt::sim::Simulator>(
      {.description = "MuJoCo 2.2 (headless), MJCF generated from the robot spec: armature, joint damping and limits, "
                      "loop closures as tendon equality constraints, sphere contacts at the spec's contact points, 2 kHz",
       .options =
           {{"time_step", OptionType::kNumber, d.time_step, "simulation time step, s (5e-4: 2 kHz)"},
            {"integrator", OptionType::kString, d.integrator,
             "\"euler\" (semi-implicit, joint damping implicit), \"implicit\" (implicit in velocity) or \"rk4\"",
             {"euler", "implicit", "rk4"}},
            {"solver", OptionType::kString, d.solver, "constraint solver: \"newton\", \"cg\" or \"pgs\"",
             {"newton", "cg", "pgs"}},
            {"solver_iterations", OptionType::kInt, d.solver_iterations, "maximum constraint solver iterations per step"},
            {"tolerance", OptionType::kNumber, d.tolerance, "constraint solver tolerance (early stop), >= 0"},
            {"cone", OptionType::kString, d.cone, "friction cone: \"pyramidal\" or \"elliptic\"",
             {"pyramidal", "elliptic"}},
            {"impratio", OptionType::kNumber, d.impratio,
             "ratio of frictional to normal constraint impedance (> 1: harder friction), > 0"},
            {"noslip_iterations", OptionType::kInt, d.noslip_iterations,
             "iterations of MuJoCo's no-slip post-pass on the friction forces (0: off; > 0 removes the creep of "
             "sticking feet that soft friction constraints allow)"},
            {"friction", OptionType::kNumber, d.friction, "Coulomb friction coefficient of the contact points"},
            {"contact_solref", OptionType::kArray, d.contact_solref,
             "contact softness [time constant s (MuJoCo uses at least 2 time steps), damping ratio]"},
            {"contact_solimp", OptionType::kArray, d.contact_solimp,
             "contact impedance [dmin, dmax, width m, midpoint, power]"},
            {"equality_solref", OptionType::kArray, d.equality_solref,
             "loop-closure (rod) softness [time constant s, damping ratio]"},
            {"equality_solimp", OptionType::kArray, d.equality_solimp, "loop-closure impedance [dmin, dmax, width, mid, power]"},
            {"contact_radius", OptionType::kNumber, d.contact_radius,
             "radius of the sphere at each contact point, m (the ground is offset so the point itself touches)"},
            {"joint_limits", OptionType::kBool, d.joint_limits, "enforce the URDF joint position limits"},
            {"armature", OptionType::kBool, d.armature, "include the rotor inertia (armature) of the joints"},
            {"damping", OptionType::kBool, d.damping, "include the joint damping"},
            {"warm_start", OptionType::kBool, d.warm_start, "warm-start the constraint solver from the last step"}},
       .check_options =
           [](const nlohmann::json& o, std::vector<romopt::Issue>& issues) {
             const double dt = o.at("time_step").get<double>();
             if (!(dt >= 1e-5 && dt <= 0.01)) issues.push_back({"/time_step", "must be within [1e-5, 0.01] s"});
             if (!(o.at("friction").get<double>() >= 0.0)) issues.push_back({"/friction", "must be >= 0"});
             if (o.at("solver_iterations").get<int>() < 1) issues.push_back({"/solver_iterations", "must be at least 1"});
             if (o.at("noslip_iterations").get<int>() < 0) issues.push_back({"/noslip_iterations", "must be >= 0"});
             if (!(o.at("tolerance").get<double>() >= 0.0)) issues.push_back({"/tolerance", "must be >= 0"});
             if (!(o.at("impratio").get<double>() > 0.0)) issues.push_back({"/impratio", "must be > 0"});
             const double r = o.at("contact_radius").get<double>();
             if (!(r > 0.0 && r <= 0.05)) issues.push_back({"/contact_radius", "must be within (0, 0.05] m"});
             check_solref(o, "contact_solref", dt, issues);
             check_solref(o, "equality_solref", dt, issues);
             check_solimp(o, "contact_solimp", issues);
             check_solimp(o, "equality_solimp", issues);
           },
       .create = [](const romopt::plugin::Options& o) {
         return std::make_unique<romopt::sim::mujoco_internal::MujocoSimulator>(from_options(o));
       }});
}

}  // namespace

ROMOPT_PLUGIN("mujoco", "simulator", "1.0.0", register_mujoco)
