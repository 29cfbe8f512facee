// fingerprints_match: a checkpoint resumes when its fingerprint is this run's, or lacks only
// settings that this run leaves at their defaults (checkpoints written before those settings existed).
#include <gtest/gtest.h>

#include "romopt/study/checkpoint_fingerprint.h"

using nlohmann::json;
using romopt::plugin::OptionSpecs;
using romopt::plugin::OptionType;

TEST(CheckpointFingerprint, MissingSettingsMatchOnlyAtTheirDefaults) {
  const OptionSpecs specs = {{"seed", OptionType::kInt, 0, "seed"}, {"shift", OptionType::kBool, true, "a newer setting"}};
  const json current = {{"robot", {{"plugin", "cassie"}}}, {"settings", {{"seed", 3}, {"shift", true}}}};
  EXPECT_TRUE(romopt::study::fingerprints_match(current, current, specs));
  json older = current;
  older["settings"].erase("shift");
  EXPECT_TRUE(romopt::study::fingerprints_match(older, current, specs));  // written before "shift" existed
  json off = current;
  off["settings"]["shift"] = false;
  EXPECT_FALSE(romopt::study::fingerprints_match(older, off, specs));  // this run changes it
  EXPECT_FALSE(romopt::study::fingerprints_match(current, off, specs));
  json other_seed = older;
  other_seed["settings"]["seed"] = 4;
  EXPECT_FALSE(romopt::study::fingerprints_match(other_seed, current, specs));
  json no_seed = current;  // a setting with a non-default value is never ignored
  no_seed["settings"].erase("seed");
  EXPECT_FALSE(romopt::study::fingerprints_match(no_seed, current, specs));
  json other_robot = current;
  other_robot["robot"]["plugin"] = "five_link";
  EXPECT_FALSE(romopt::study::fingerprints_match(other_robot, current, specs));
  EXPECT_FALSE(romopt::study::fingerprints_match(json(), current, specs));
}
