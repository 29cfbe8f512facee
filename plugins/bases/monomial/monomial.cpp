// Basis plugin `monomial`: all monomials of total degree ≤ order of the chosen inputs, constant
// included (romopt::rom::MonomialBasis; order and exponents in docs/rom.md).
#include "romopt/plugin/registrar.h"
#include "romopt/rom/bases.h"

namespace {
using romopt::plugin::OptionType;

void register_me(romopt::plugin::Registrar& r) {
  r.add<romopt::rom::Basis>(
      {.description = "All monomials up to `order` of the inputs x[indices] (all inputs if empty), constant "
                      "included; graded, descending-lexicographic order; exponents in the description",
       .options = {{"input_size", OptionType::kInt, nullptr, "length of the input vector x"},
                   {"order", OptionType::kInt, 2, "highest total degree (0..12)"},
                   {"indices", OptionType::kArray, nlohmann::json::array(),
                    "indices of the inputs used (empty: all, in order)"},
                   {"names", OptionType::kArray, nlohmann::json::array(),
                    "a name per used input for feature names (empty: x<index>)"}},
       .check_options = nullptr,
       .create = [](const romopt::plugin::Options& o) -> std::unique_ptr<romopt::rom::Basis> {
         return std::make_unique<romopt::rom::MonomialBasis>(
             o.get<int>("input_size"), o.get<int>("order"), o.get<std::vector<int>>("indices"),
             o.get<std::vector<std::string>>("names"));
       }});
}
}  // namespace

ROMOPT_PLUGIN("monomial", "basis", "1.0.0", register_me)
