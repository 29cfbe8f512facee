// Basis plugin `trigonometric`: products Π sin^a(x_i) cos^b(x_i) of total degree ≤ order of the
// chosen inputs, constant included (romopt::rom::TrigonometricBasis; family in docs/rom.md).
#include "romopt/plugin/registrar.h"
#include "romopt/rom/bases.h"

namespace {
using romopt::plugin::OptionType;

void register_me(romopt::plugin::Registrar& r) {
  r.add<romopt::rom::Basis>(
      {.description = "Trigonometric monomials prod_i sin^a_i(x_i) cos^b_i(x_i), sum(a_i + b_i) <= order, of "
                      "the inputs x[indices]; b_i <= 1 when `independent` (a linearly independent family)",
       .options = {{"input_size", OptionType::kInt, nullptr, "length of the input vector x"},
                   {"order", OptionType::kInt, 2, "highest total degree (0..12)"},
                   {"indices", OptionType::kArray, nlohmann::json::array(),
                    "indices of the inputs used (empty: all, in order)"},
                   {"independent", OptionType::kBool, true,
                    "cos exponents at most 1 (drops features dependent through sin^2 + cos^2 = 1)"},
                   {"names", OptionType::kArray, nlohmann::json::array(),
                    "a name per used input for feature names (empty: x<index>)"}},
       .check_options = nullptr,
       .create = [](const romopt::plugin::Options& o) -> std::unique_ptr<romopt::rom::Basis> {
         return std::make_unique<romopt::rom::TrigonometricBasis>(
             o.get<int>("input_size"), o.get<int>("order"), o.get<std::vector<int>>("indices"),
             o.get<bool>("independent"), o.get<std::vector<std::string>>("names"));
       }});
}
}  // namespace

ROMOPT_PLUGIN("trigonometric", "basis", "1.0.0", register_me)
