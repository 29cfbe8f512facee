// Simulator plugin `bullet`: Bullet's Featherstone btMultiBody in double precision, built from the
// robot's parsed multibody model (see bullet_simulator.h and docs/sims.md).
#include <memory>

#include "bullet_simulator.h"
#include "romopt/plugin/abi.h"
#include "romopt/plugin/registrar.h"

namespace {

using romopt::plugin::OptionType;
using romopt::sim::bullet_internal::BulletOptions;

BulletOptions from_options(const romopt::plugin::Options& o) {
  BulletOptions b;
  b.time_step = o.get<double>("time_step");
  b.friction = o.get<double>("friction");
  b.solver_iterations = o.get<int>("solver_iterations");
  b.non_contact_iterations = o.get<int>("non_contact_iterations");
  b.solver = o.get<std::string>("solver");
  b.erp = o.get<double>("erp");
  b.contact_erp = o.get<double>("contact_erp");
  b.contact_cfm = o.get<double>("contact_cfm");
  b.contact_stiffness = o.get<double>("contact_stiffness");
  b.contact_damping = o.get<double>("contact_damping");
  b.friction_anchors = o.get<bool>("friction_anchors");
  b.friction_erp = o.get<double>("friction_erp");
  b.contact_radius = o.get<double>("contact_radius");
  b.joint_limits = o.get<bool>("joint_limits");
  b.armature = o.get<bool>("armature");
  b.warm_start = o.get<bool>("warm_start");
  return b;
}

void register_bullet(romopt::plugin::Registrar& r) {
  const BulletOptions d;
  r.add<romopt::sim::Simulator>(
      {.description = "Bullet 3 Featherstone btMultiBody (double): armature as geared flywheels, joint damping and "
                      "limits, loop closures as rods, sphere contacts at the spec's contact points, 2 kHz",
       .options =
           {{"time_step", OptionType::kNumber, d.time_step, "simulation time step, s (5e-4: 2 kHz)"},
            {"friction", OptionType::kNumber, d.friction, "Coulomb friction coefficient of the contact points"},
            {"solver_iterations", OptionType::kInt, d.solver_iterations,
             "constraint solver iterations per step (sequential impulses)"},
            {"non_contact_iterations", OptionType::kInt, d.non_contact_iterations,
             "inner iterations over the joint rows (loop closures, limits, armature) per solver iteration"},
            {"solver", OptionType::kString, d.solver,
             "constraint solver: \"pgs\" (projected Gauss-Seidel / sequential impulses) or \"dantzig\" (direct MLCP)",
             {"pgs", "dantzig"}},
            {"erp", OptionType::kNumber, d.erp, "error reduction per step of joint limits and loop closures, [0, 1]"},
            {"contact_erp", OptionType::kNumber, d.contact_erp, "error reduction per step of ground penetration, [0, 1]"},
            {"contact_cfm", OptionType::kNumber, d.contact_cfm, "constraint force mixing of contacts (softness), >= 0"},
            {"contact_stiffness", OptionType::kNumber, d.contact_stiffness,
             "contact spring stiffness, N/m; > 0 replaces contact_erp/contact_cfm by a spring-damper"},
            {"contact_damping", OptionType::kNumber, d.contact_damping, "contact damping, N*s/m (with contact_stiffness)"},
            {"friction_anchors", OptionType::kBool, d.friction_anchors,
             "positional friction: a sticking contact is pulled back to where it touched down"},
            {"friction_erp", OptionType::kNumber, d.friction_erp, "error reduction per step of friction anchors, [0, 1]"},
            {"contact_radius", OptionType::kNumber, d.contact_radius,
             "radius of the sphere at each contact point, m (the ground is offset so the point itself touches)"},
            {"joint_limits", OptionType::kBool, d.joint_limits, "enforce the URDF joint position limits"},
            {"armature", OptionType::kBool, d.armature, "include the rotor inertia (armature) of the joints"},
            {"warm_start", OptionType::kBool, d.warm_start, "warm-start the constraint solver from the last step"}},
       .check_options =
           [](const nlohmann::json& o, std::vector<romopt::Issue>& issues) {
             const double dt = o.at("time_step").get<double>();
             if (!(dt >= 1e-5 && dt <= 0.01)) issues.push_back({"/time_step", "must be within [1e-5, 0.01] s"});
             if (!(o.at("friction").get<double>() >= 0.0)) issues.push_back({"/friction", "must be >= 0"});
             if (o.at("solver_iterations").get<int>() < 1) issues.push_back({"/solver_iterations", "must be at least 1"});
             if (o.at("non_contact_iterations").get<int>() < 1)
               issues.push_back({"/non_contact_iterations", "must be at least 1"});
             for (const char* k : {"erp", "contact_erp", "friction_erp"}) {
               const double e = o.at(k).get<double>();
               if (!(e >= 0.0 && e <= 1.0)) issues.push_back({std::string("/") + k, "must be within [0, 1]"});
             }
             for (const char* k : {"contact_cfm", "contact_stiffness", "contact_damping"})
               if (!(o.at(k).get<double>() >= 0.0)) issues.push_back({std::string("/") + k, "must be >= 0"});
             const double r = o.at("contact_radius").get<double>();
             if (!(r > 0.0 && r <= 0.05)) issues.push_back({"/contact_radius", "must be within (0, 0.05] m"});
           },
       .create = [](const romopt::plugin::Options& o) {
         return std::make_unique<romopt::sim::bullet_internal::BulletSimulator>(from_options(o));
       }});
}

}  // namespace

ROMOPT_PLUGIN("bullet", "simulator", "1.0.0", register_bullet)
