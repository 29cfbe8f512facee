// Experiment files: parsing, validation against the schema of the study they name (two fixture
// schemas here: the parser knows no study of its own), and the messages.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "romopt/common/error.h"
#include "romopt/experiment/experiment.h"

using romopt::InputError;
using romopt::experiment::StudySchema;
using romopt::experiment::StudySchemas;
using romopt::plugin::Registry;
using ::testing::HasSubstr;

namespace {
// Every section optional, no settings; and one that requires a controller.
const StudySchema kSections{"sections",
                            {{"controller", "controller", false, "a controller"},
                             {"solver", "nlp_solver", false, "an NLP solver"}},
                            {}};
const StudySchema kNeedsController{"needs_controller", {{"controller", "controller", true, "a controller"}}, {}};
const StudySchemas kStudies{&kSections, &kNeedsController};

Registry& fixture_registry() {
  static Registry reg = [] {
    Registry r;
    r.load_search_path({std::string(ROMOPT_FIXTURE_DIR) + "/good"});
    return r;
  }();
  return reg;
}

romopt::experiment::Experiment parse_experiment(const std::string& text, const std::string& file) {
  return romopt::experiment::parse_experiment(text, file, kStudies, fixture_registry());
}

std::string error_of(const std::string& text) {
  try {
    parse_experiment(text, "exp.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "<no error>";
}
}  // namespace

TEST(Experiment, ValidExperimentFillsDefaults) {
  auto e = parse_experiment(R"({"study": "sections", "description": "d",
      "controller": {"plugin": "fixture_good", "options": {"value": 3}}})", "exp.json");
  EXPECT_EQ(e.study, "sections");
  EXPECT_EQ(e.description, "d");
  ASSERT_TRUE(e.has("controller"));
  EXPECT_EQ(e.section("controller").options["value"], 3);
  EXPECT_DOUBLE_EQ(e.section("controller").options["period"].get<double>(), 0.001);
  EXPECT_EQ(e.section("controller").pointer, "/controller");
}

TEST(Experiment, MalformedJsonGivesLineAndColumn) {
  const std::string msg = error_of("{\n  \"study\": \"sections\",\n  \"controller\": {plugin: 1}\n}");
  EXPECT_THAT(msg, HasSubstr("exp.json:3:18"));
  EXPECT_THAT(msg, HasSubstr("line 3, column 18"));
}

TEST(Experiment, TruncatedJsonGivesLineAndColumn) {
  const std::string msg = error_of("{\"study\": \"sections\",\n");
  EXPECT_THAT(msg, HasSubstr("exp.json:2:"));
  EXPECT_THAT(msg, HasSubstr("malformed JSON"));
}

TEST(Experiment, UnknownTopLevelKeyIsRejected) {
  const std::string msg = error_of(R"({"study": "sections", "solvr": {}})");
  EXPECT_THAT(msg, HasSubstr("exp.json:/solvr: unknown key for study 'sections'"));
  EXPECT_THAT(msg, HasSubstr("solver"));  // the known keys are listed
}

TEST(Experiment, WrongOptionTypeHasItsPointer) {
  const std::string msg = error_of(R"({"study": "sections",
      "controller": {"plugin": "fixture_good", "options": {"value": "x"}}})");
  EXPECT_THAT(msg, HasSubstr("/controller/options/value: expected a number, got \"x\""));
}

TEST(Experiment, UnknownPluginIsNamedWithTheKnownOnes) {
  const std::string msg = error_of(R"({"study": "sections", "controller": {"plugin": "nosuch"}})");
  EXPECT_THAT(msg, HasSubstr("exp.json:/controller/plugin: unknown controller plugin 'nosuch'"));
  EXPECT_THAT(msg, HasSubstr("known: fixture_good"));
}

TEST(Experiment, UnknownKeyInASection) {
  const std::string msg = error_of(R"({"study": "sections", "controller": {"plugin": "fixture_good", "opts": {}}})");
  EXPECT_THAT(msg, HasSubstr("exp.json:/controller/opts: unknown key"));
}

TEST(Experiment, EveryProblemIsReportedAtOnce) {
  try {
    parse_experiment(R"({"study": "sections", "x": 1, "controller": {"plugin": "fixture_good",
        "options": {"value": "x", "steps": 1.5}}})", "exp.json");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.issues().size(), 3u) << e.what();
  }
}

TEST(Experiment, MissingOrUnknownStudy) {
  EXPECT_THAT(error_of(R"({"robot": {}})"), HasSubstr("exp.json:/study: missing"));
  EXPECT_THAT(error_of(R"({"study": "nope"})"), HasSubstr("unknown study 'nope' (one of: sections, needs_controller)"));
  EXPECT_THAT(error_of(R"({"study": 3})"), HasSubstr("exp.json:/study: expected a string, got 3"));
  EXPECT_THAT(error_of("[1, 2]"), HasSubstr("expected a JSON object"));
}

TEST(Experiment, ASectionTheStudyRequiresIsMissing) {
  EXPECT_THAT(error_of(R"({"study": "needs_controller"})"), HasSubstr("exp.json:/controller: missing controller section"));
  EXPECT_EQ(error_of(R"({"study": "needs_controller", "controller": {"plugin": "fixture_good"}})"), "<no error>");
}

TEST(Experiment, UnknownSettingIsRejected) {
  EXPECT_THAT(error_of(R"({"study": "sections", "settings": {"foo": 1}})"),
              HasSubstr("exp.json:/settings/foo: unknown option"));
}

TEST(Experiment, MissingFileIsNamed) {
  try {
    romopt::experiment::load_experiment("/no/such/exp.json", kStudies, fixture_registry());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/no/such/exp.json: cannot read file"));
  }
}
