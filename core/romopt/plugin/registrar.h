#pragma once
// What a plugin sees of the host: the Registrar passed to its registration function.
//
//   void register_my_solver(romopt::plugin::Registrar& r) {
//     r.add<romopt::optim::NlpSolver>({
//         .description = "My solver",
//         .options = {{"tol", OptionType::kNumber, 1e-8, "convergence tolerance"}},
//         .create = [](const Options& o) { return std::make_unique<MySolver>(o); }});
//   }
//   ROMOPT_PLUGIN("my_solver", "nlp_solver", "1.0", register_my_solver)
//
// Interface is one of the kinds' abstract classes; each declares `static constexpr const char*
// kKind`, one of the kinds of romopt::plugin::kInterfaces (abi.h). The create/destroy functions
// are instantiated inside the plugin, so objects are built and deleted by the library that owns
// their code.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "romopt/plugin/abi.h"
#include "romopt/plugin/options.h"

namespace romopt::plugin {

/// Type-erased factory as stored by the host.
struct FactoryRecord {
  std::string kind;
  std::string description;
  OptionSpecs options;
  /// Undeclared option keys are passed through to `check_options`/`create` instead of rejected
  /// (e.g. a solver that forwards its native options).
  bool open_options = false;
  /// Optional extra validation of the (filled) options; append issues with where = "/key".
  std::function<void(const nlohmann::json& options, std::vector<Issue>& issues)> check_options;
  std::function<void*(const Options&)> create;
  void (*destroy)(void*) = nullptr;
};

template <class Interface>
struct Factory {
  std::string description;
  OptionSpecs options;
  bool open_options = false;
  std::function<void(const nlohmann::json&, std::vector<Issue>&)> check_options;
  std::function<std::unique_ptr<Interface>(const Options&)> create;
};

class Registrar {
 public:
  virtual ~Registrar() = default;

  /// Registers a factory of `Interface::kKind` under the plugin's name. A plugin may add
  /// factories of several kinds (e.g. an NLP solver that also serves as a QP solver).
  template <class Interface>
  void add(Factory<Interface> f) {
    static_assert(interface_version(Interface::kKind) != 0,
                  "Registrar::add: Interface::kKind is not one of romopt::plugin::kInterfaces' kinds");
    FactoryRecord rec;
    rec.kind = Interface::kKind;
    rec.description = std::move(f.description);
    rec.options = std::move(f.options);
    rec.open_options = f.open_options;
    rec.check_options = std::move(f.check_options);
    auto create = std::move(f.create);
    rec.create = [create](const Options& o) -> void* {
      std::unique_ptr<Interface> p = create(o);
      return static_cast<void*>(p.release());
    };
    rec.destroy = [](void* p) { delete static_cast<Interface*>(p); };
    add_record(std::move(rec));
  }

 protected:
  virtual void add_record(FactoryRecord rec) = 0;
};

}  // namespace romopt::plugin
