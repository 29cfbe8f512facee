// Experiment files: parsing, validation against the study's declaration, and the messages.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "romopt/common/error.h"
#include "romopt/experiment/experiment.h"

using romopt::InputError;
using romopt::experiment::parse_experiment;
using romopt::plugin::Registry;
using ::testing::HasSubstr;

namespace {
Registry& fixture_registry() {
  static Registry reg = [] {
    Registry r;
    r.load_search_path({std::string(ROMOPT_FIXTURE_DIR) + "/good"});
    return r;
  }();
  return reg;
}

std::string error_of(const std::string& text) {
  try {
    parse_experiment(text, "exp.json", fixture_registry());
  } catch (const InputError& e) {
    return e.what();
  }
  return "<no error>";
}
}  // namespace

TEST(Experiment, ValidExperimentFillsDefaults) {
  auto e = parse_experiment(R"({"study": "describe", "description": "d",
      "controller": {"plugin": "fixture_good", "options": {"value": 3}}})", "exp.json", fixture_registry());
  EXPECT_EQ(e.study, "describe");
  EXPECT_EQ(e.description, "d");
  ASSERT_TRUE(e.has("controller"));
  EXPECT_EQ(e.section("controller").options["value"], 3);
  EXPECT_DOUBLE_EQ(e.section("controller").options["period"].get<double>(), 0.001);
  EXPECT_EQ(e.section("controller").pointer, "/controller");
}

TEST(Experiment, MalformedJsonGivesLineAndColumn) {
  const std::string msg = error_of("{\n  \"study\": \"describe\",\n  \"controller\": {plugin: 1}\n}");
  EXPECT_THAT(msg, HasSubstr("exp.json:3:18"));
  EXPECT_THAT(msg, HasSubstr("line 3, column 18"));
}

TEST(Experiment, TruncatedJsonGivesLineAndColumn) {
  const std::string msg = error_of("{\"study\": \"describe\",\n");
  EXPECT_THAT(msg, HasSubstr("exp.json:2:"));
  EXPECT_THAT(msg, HasSubstr("malformed JSON"));
}

TEST(Experiment, UnknownTopLevelKeyIsRejected) {
  const std::string msg = error_of(R"({"study": "describe", "solvr": {}})");
  EXPECT_THAT(msg, HasSubstr("exp.json:/solvr: unknown key for study 'describe'"));
  EXPECT_THAT(msg, HasSubstr("solver"));  // the known keys are listed
}

TEST(Experiment, WrongOptionTypeHasItsPointer) {
  const std::string msg = error_of(R"({"study": "describe",
      "controller": {"plugin": "fixture_good", "options": {"value": "x"}}})");
  EXPECT_THAT(msg, HasSubstr("/controller/options/value: expected a number, got \"x\""));
}

TEST(Experiment, UnknownPluginIsNamedWithTheKnownOnes) {
  const std::string msg = error_of(R"({"study": "describe", "controller": {"plugin": "nosuch"}})");
  EXPECT_THAT(msg, HasSubstr("exp.json:/controller/plugin: unknown controller plugin 'nosuch'"));
  EXPECT_THAT(msg, HasSubstr("known: fixture_good"));
}

TEST(Experiment, UnknownKeyInASection) {
  const std::string msg = error_of(R"({"study": "describe", "controller": {"plugin": "fixture_good", "opts": {}}})");
  EXPECT_THAT(msg, HasSubstr("exp.json:/controller/opts: unknown key"));
}

TEST(Experiment, EveryProblemIsReportedAtOnce) {
  try {
    parse_experiment(R"({"study": "describe", "x": 1, "controller": {"plugin": "fixture_good",
        "options": {"value": "x", "steps": 1.5}}})", "exp.json", fixture_registry());
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.issues().size(), 3u) << e.what();
  }
}

TEST(Experiment, MissingOrUnknownStudy) {
  EXPECT_THAT(error_of(R"({"robot": {}})"), HasSubstr("exp.json:/study: missing"));
  EXPECT_THAT(error_of(R"({"study": "nope"})"), HasSubstr("unknown study 'nope' (one of: describe"));
  EXPECT_THAT(error_of(R"({"study": 3})"), HasSubstr("exp.json:/study: expected a string, got 3"));
  EXPECT_THAT(error_of("[1, 2]"), HasSubstr("expected a JSON object"));
}

TEST(Experiment, UnknownSettingIsRejected) {
  EXPECT_THAT(error_of(R"({"study": "describe", "settings": {"foo": 1}})"),
              HasSubstr("exp.json:/settings/foo: unknown option"));
}

TEST(Experiment, MissingFileIsNamed) {
  try {
    romopt::experiment::load_experiment("/no/such/exp.json", fixture_registry());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/no/such/exp.json: cannot read file"));
  }
}
