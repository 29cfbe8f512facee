#pragma once
// The binary contract between romopt and a plugin library.
//
// A plugin is a shared library that exports exactly one C symbol, `romopt_plugin_entry`, which
// returns a pointer to a static `romopt_plugin_info`. Everything else in the library is hidden
// (-fvisibility=hidden). The host checks api_version and struct_size, then calls
// register_factories with its Registrar (see registrar.h), through which the plugin adds the
// factories of the objects it provides. Use the ROMOPT_PLUGIN macro rather than writing this by
// hand.
#include <cstdint>

/// Bump when the struct below, the Registrar, or any interface header changes incompatibly.
#define ROMOPT_PLUGIN_API_VERSION 1
#define ROMOPT_PLUGIN_ENTRY_SYMBOL "romopt_plugin_entry"

extern "C" {
struct romopt_plugin_info {
  std::uint32_t api_version;  ///< ROMOPT_PLUGIN_API_VERSION the plugin was built against
  std::uint32_t struct_size;  ///< sizeof(romopt_plugin_info) in the plugin's build
  const char* name;           ///< plugin name used in experiments, e.g. "ipopt"
  const char* kind;           ///< primary kind: robot, basis, nlp_solver, qp_solver, simulator, controller, executor
  const char* version;        ///< the plugin's own version string
  /// Called once by the host with a `romopt::plugin::Registrar*`.
  void (*register_factories)(void* registrar);
};
typedef const romopt_plugin_info* (*romopt_plugin_entry_fn)(void);
}

#define ROMOPT_PLUGIN_EXPORT extern "C" __attribute__((visibility("default")))

/// Defines the entry symbol. REGISTER is a function `void REGISTER(romopt::plugin::Registrar&)`.
#define ROMOPT_PLUGIN(NAME, KIND, VERSION, REGISTER)                                      \
  static void romopt_plugin_register_thunk_(void* r) {                                    \
    REGISTER(*static_cast<::romopt::plugin::Registrar*>(r));                              \
  }                                                                                       \
  ROMOPT_PLUGIN_EXPORT const romopt_plugin_info* romopt_plugin_entry(void) {              \
    static const romopt_plugin_info info{ROMOPT_PLUGIN_API_VERSION,                       \
                                         static_cast<std::uint32_t>(sizeof(romopt_plugin_info)), \
                                         NAME, KIND, VERSION, &romopt_plugin_register_thunk_}; \
    return &info;                                                                         \
  }
