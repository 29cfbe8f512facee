#pragma once
// The binary contract between romopt and a plugin library.
//
// A plugin is a shared library that exports exactly one C symbol, `romopt_plugin_entry`, which
// returns a pointer to a static `romopt_plugin_info`. Everything else in the library is hidden
// (-fvisibility=hidden). C++ objects (std::string, std::function, nlohmann::json, Eigen types,
// the interfaces' vtables) cross this boundary, so before the host calls register_factories
// with its Registrar (see registrar.h) it checks, from plain C data the plugin compiled in:
//   - api_version and struct_size: the layout of this struct and of the Registrar;
//   - abi_tag: the compiler, the C++ standard library, nlohmann_json and Eigen (with its
//     alignment) that the plugin was built with, against the host's;
//   - interfaces: the version of every kind's interface class the plugin was built against;
//   - name and kind against the file name, `romopt_<kind>_<name>.so`.
// Use the ROMOPT_PLUGIN macro rather than writing this by hand: it fills in the plugin's build's
// values of all of these.
#include <cstdint>
#include <version>  // the standard library's version macros

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

/// Bump when the struct below or the Registrar (registrar.h) changes incompatibly.
#define ROMOPT_PLUGIN_API_VERSION 3
#define ROMOPT_PLUGIN_ENTRY_SYMBOL "romopt_plugin_entry"

extern "C" {
/// One kind's interface and its version.
struct romopt_plugin_interface {
  const char* kind;
  std::uint32_t version;
};

struct romopt_plugin_info {
  std::uint32_t api_version;  ///< ROMOPT_PLUGIN_API_VERSION the plugin was built against
  std::uint32_t struct_size;  ///< sizeof(romopt_plugin_info) in the plugin's build
  const char* abi_tag;        ///< ROMOPT_PLUGIN_ABI_TAG in the plugin's build
  /// romopt::plugin::kInterfaces in the plugin's build: every kind, not only the ones it
  /// provides, since a plugin also calls objects of other kinds (a controller calls a robot, a
  /// basis and a QP solver).
  const romopt_plugin_interface* interfaces;
  std::uint32_t interface_count;
  const char* name;     ///< plugin name used in experiments, e.g. "ipopt"
  const char* kind;     ///< primary kind: one of kInterfaces' kinds
  const char* version;  ///< the plugin's own version string
  /// Called once by the host with a `romopt::plugin::Registrar*`.
  void (*register_factories)(void* registrar);
};
typedef const romopt_plugin_info* (*romopt_plugin_entry_fn)(void);
}

namespace romopt::plugin {

/// The kinds of object a plugin may provide, each with the version of its interface class. Bump
/// a kind's version on any incompatible change to that class or to a type it passes by value or
/// reference (a virtual added, removed or reordered, a signature changed, a member of a struct
/// it takes): plugins built against the old version are then refused at load. Not `inline`, so
/// that every translation unit, and so every plugin, has its own copy of its build's values.
constexpr romopt_plugin_interface kInterfaces[] = {
    {"robot", 2},       // romopt::robot::Robot (romopt/robot/robot.h)
    {"basis", 1},       // romopt::rom::Basis (romopt/rom/basis.h)
    {"nlp_solver", 2},  // romopt::optim::NlpSolver (romopt/optim/nlp_solver.h)
    {"qp_solver", 1},   // romopt::optim::QpSolver (romopt/optim/qp_solver.h)
    {"simulator", 2},   // romopt::sim::Simulator (romopt/sim/simulator.h)
    {"controller", 2},  // romopt::control::Controller (romopt/control/controller.h)
    {"executor", 1},    // romopt::exec::Executor (romopt/exec/executor.h)
};

/// The version of `kind`'s interface in this build; 0 for a kind that is not in kInterfaces.
constexpr std::uint32_t interface_version(const char* kind) {
  for (const auto& i : kInterfaces) {
    const char *a = i.kind, *b = kind;
    while (*a && *a == *b) ++a, ++b;
    if (*a == *b) return i.version;
  }
  return 0;
}

}  // namespace romopt::plugin

#define ROMOPT_PLUGIN_STR_(x) #x
#define ROMOPT_PLUGIN_STR(x) ROMOPT_PLUGIN_STR_(x)

#if defined(__clang__)
#define ROMOPT_PLUGIN_ABI_COMPILER "clang-" ROMOPT_PLUGIN_STR(__clang_major__)
#elif defined(__GNUC__)
#define ROMOPT_PLUGIN_ABI_COMPILER "gcc-" ROMOPT_PLUGIN_STR(__GNUC__)
#else
#error "romopt plugins are built with GCC or Clang"
#endif

#if defined(_GLIBCXX_RELEASE)
#define ROMOPT_PLUGIN_ABI_STDLIB                                              \
  " stdlib=libstdc++-" ROMOPT_PLUGIN_STR(_GLIBCXX_RELEASE) " cxx11_abi=" \
      ROMOPT_PLUGIN_STR(_GLIBCXX_USE_CXX11_ABI)
#elif defined(_LIBCPP_VERSION)
#define ROMOPT_PLUGIN_ABI_STDLIB                                     \
  " stdlib=libc++-" ROMOPT_PLUGIN_STR(_LIBCPP_VERSION) " libcpp_abi=" \
      ROMOPT_PLUGIN_STR(_LIBCPP_ABI_VERSION)
#else
#error "romopt plugins are built against libstdc++ or libc++"
#endif

/// What C++ objects crossing the entry depend on, as space-separated key=value fields. The host
/// compares its own with the plugin's and names the fields that differ.
#define ROMOPT_PLUGIN_ABI_TAG                                                                  \
  "compiler=" ROMOPT_PLUGIN_ABI_COMPILER ROMOPT_PLUGIN_ABI_STDLIB                               \
  " nlohmann_json=" ROMOPT_PLUGIN_STR(NLOHMANN_JSON_VERSION_MAJOR) "." ROMOPT_PLUGIN_STR(       \
      NLOHMANN_JSON_VERSION_MINOR) "." ROMOPT_PLUGIN_STR(NLOHMANN_JSON_VERSION_PATCH)           \
  " json_diagnostics=" ROMOPT_PLUGIN_STR(JSON_DIAGNOSTICS)                                     \
  " eigen=" ROMOPT_PLUGIN_STR(EIGEN_WORLD_VERSION) "." ROMOPT_PLUGIN_STR(                       \
      EIGEN_MAJOR_VERSION) "." ROMOPT_PLUGIN_STR(EIGEN_MINOR_VERSION)                           \
  " eigen_max_align_bytes=" ROMOPT_PLUGIN_STR(EIGEN_MAX_ALIGN_BYTES)                           \
  " eigen_max_static_align_bytes=" ROMOPT_PLUGIN_STR(EIGEN_MAX_STATIC_ALIGN_BYTES)

#define ROMOPT_PLUGIN_EXPORT extern "C" __attribute__((visibility("default")))

/// Defines the entry symbol. NAME and KIND must match the file name, `romopt_<KIND>_<NAME>.so`,
/// which romopt_add_plugin gives it. REGISTER is a function `void REGISTER(romopt::plugin::Registrar&)`.
#define ROMOPT_PLUGIN(NAME, KIND, VERSION, REGISTER)                                          \
  static_assert(::romopt::plugin::interface_version(KIND) != 0,                               \
                "ROMOPT_PLUGIN: KIND is not one of romopt::plugin::kInterfaces' kinds");      \
  static void romopt_plugin_register_thunk_(void* r) {                                        \
    REGISTER(*static_cast<::romopt::plugin::Registrar*>(r));                                  \
  }                                                                                           \
  ROMOPT_PLUGIN_EXPORT const romopt_plugin_info* romopt_plugin_entry(void) {                  \
    static const romopt_plugin_info info{                                                     \
        ROMOPT_PLUGIN_API_VERSION,                                                            \
        static_cast<std::uint32_t>(sizeof(romopt_plugin_info)),                               \
        ROMOPT_PLUGIN_ABI_TAG,                                                                \
        ::romopt::plugin::kInterfaces,                                                        \
        static_cast<std::uint32_t>(sizeof(::romopt::plugin::kInterfaces) /                    \
                                   sizeof(::romopt::plugin::kInterfaces[0])),                 \
        NAME,                                                                                 \
        KIND,                                                                                 \
        VERSION,                                                                              \
        &romopt_plugin_register_thunk_};                                                      \
    return &info;                                                                             \
  }
