#include "romopt/study/checkpoint_fingerprint.h"

namespace romopt::study {

bool fingerprints_match(const nlohmann::json& stored, const nlohmann::json& current, const plugin::OptionSpecs& settings) {
  if (stored == current) return true;
  if (!stored.is_object() || !current.is_object() || !stored.contains("settings") || !current.contains("settings"))
    return false;
  nlohmann::json cur = current;
  for (const auto& spec : settings) {
    const std::string& k = spec.name;
    if (!stored["settings"].contains(k) && cur["settings"].contains(k) && cur["settings"][k] == spec.default_value)
      cur["settings"].erase(k);
  }
  return stored == cur;
}

}  // namespace romopt::study
