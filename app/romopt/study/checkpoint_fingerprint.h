#pragma once
// Whether a checkpoint may be resumed by this run: its fingerprint (the settings, plugins and
// inputs that decide the results) must match this run's. A setting the checkpoint does not
// know, because it was written before the setting existed, matches when this run leaves it at
// its default, so checkpoints of older versions still resume.
#include <nlohmann/json.hpp>

#include "romopt/plugin/options.h"

namespace romopt::study {

/// `stored` and `current` are {…, "settings": {…}} objects; `settings` the study's settings.
bool fingerprints_match(const nlohmann::json& stored, const nlohmann::json& current, const plugin::OptionSpecs& settings);

}  // namespace romopt::study
