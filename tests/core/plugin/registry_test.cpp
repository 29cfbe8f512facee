// The plugin registry: loading, creating, and the errors of deliberately broken plugins.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "romopt/common/error.h"
#include "romopt/control/controller.h"
#include "romopt/plugin/registry.h"

using romopt::InputError;
using romopt::plugin::Registry;
using ::testing::HasSubstr;

namespace {
const std::string kFixtures = ROMOPT_FIXTURE_DIR;

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "<no error>";
}
}  // namespace

TEST(Registry, LoadsAPluginAndCreatesByName) {
  Registry reg;
  reg.load_search_path({kFixtures + "/good"});
  ASSERT_TRUE(reg.has("controller", "fixture_good"));
  const auto& d = reg.descriptor("controller", "fixture_good");
  EXPECT_EQ(d.version, "1.2.3");
  EXPECT_THAT(d.file, HasSubstr("romopt_fixture_good.so"));
  EXPECT_EQ(d.options.size(), 4u);
  auto c = reg.create<romopt::control::Controller>("fixture_good", {{"value", 2.5}});
  Eigen::VectorXd u(3), q(1), v(1);
  c->compute(0.0, q, v, u);
  EXPECT_DOUBLE_EQ(u(1), 2.5);
  EXPECT_DOUBLE_EQ(c->period(), 0.001);  // default filled in
}

TEST(Registry, ObjectsKeepTheirLibraryLoaded) {
  std::shared_ptr<romopt::control::Controller> c;
  {
    Registry reg;
    reg.load_file(kFixtures + "/good/romopt_fixture_good.so");
    c = reg.create<romopt::control::Controller>("fixture_good", {{"period", 0.5}});
  }  // the registry (and its handle) is gone; the object's handle keeps the code mapped
  EXPECT_DOUBLE_EQ(c->period(), 0.5);
  c.reset();
}

TEST(Registry, LoadingTheSameFileTwiceIsANoOp) {
  Registry reg;
  reg.load_file(kFixtures + "/good/romopt_fixture_good.so");
  EXPECT_EQ(reg.load_file(kFixtures + "/good/romopt_fixture_good.so"), "fixture_good");
  EXPECT_EQ(reg.list("controller").size(), 1u);
}

TEST(Registry, MissingEntrySymbolNamesTheFile) {
  Registry reg;
  const std::string f = kFixtures + "/no_symbol/romopt_fixture_no_symbol.so";
  const std::string msg = error_of([&] { reg.load_file(f); });
  EXPECT_THAT(msg, HasSubstr("romopt_fixture_no_symbol.so"));
  EXPECT_THAT(msg, HasSubstr("no entry symbol 'romopt_plugin_entry'"));
  EXPECT_THAT(msg, HasSubstr("is it a romopt plugin?"));
}

TEST(Registry, ApiVersionMismatchSaysGotAndExpected) {
  Registry reg;
  const std::string msg =
      error_of([&] { reg.load_file(kFixtures + "/wrong_api/romopt_fixture_wrong_api.so"); });
  EXPECT_THAT(msg, HasSubstr("romopt_fixture_wrong_api.so"));
  EXPECT_THAT(msg, HasSubstr("got 999, expected " + std::to_string(ROMOPT_PLUGIN_API_VERSION)));
  EXPECT_THAT(msg, HasSubstr("rebuild"));
}

TEST(Registry, ThrowingFactoryReportsItsMessage) {
  Registry reg;
  reg.load_search_path({kFixtures + "/throwing"});
  const std::string msg = error_of([&] {
    reg.create<romopt::control::Controller>("fixture_throwing", nlohmann::json::object(), "exp.json:/controller");
  });
  EXPECT_THAT(msg, HasSubstr("factory threw: boom: the fixture refuses to start"));
  EXPECT_THAT(msg, HasSubstr("romopt_fixture_throwing.so"));
  EXPECT_THAT(msg, HasSubstr("exp.json:/controller"));
}

TEST(Registry, DuplicateNameNamesBothFiles) {
  Registry reg;
  const std::string msg = error_of([&] { reg.load_search_path({kFixtures + "/dup"}); });
  EXPECT_THAT(msg, HasSubstr("duplicate plugin name 'fixture_dup'"));
  EXPECT_THAT(msg, HasSubstr("romopt_fixture_dup_a.so"));
  EXPECT_THAT(msg, HasSubstr("romopt_fixture_dup_b.so"));
}

TEST(Registry, UnknownPluginListsTheKnownOnes) {
  Registry reg;
  reg.load_search_path({kFixtures + "/good"});
  const std::string msg = error_of([&] {
    reg.create<romopt::control::Controller>("nope", nlohmann::json::object(), "exp.json:/controller");
  });
  EXPECT_THAT(msg, HasSubstr("exp.json:/controller/plugin"));
  EXPECT_THAT(msg, HasSubstr("unknown controller plugin 'nope'"));
  EXPECT_THAT(msg, HasSubstr("known: fixture_good"));
}

TEST(Registry, APluginMayBeNamedByItsPath) {
  Registry reg;
  auto c = reg.create<romopt::control::Controller>(kFixtures + "/good/romopt_fixture_good.so");
  EXPECT_DOUBLE_EQ(c->period(), 0.001);
  EXPECT_TRUE(reg.has("controller", "fixture_good"));
}

TEST(Registry, APathThatDoesNotExistIsAnInputError) {
  Registry reg;
  const std::string msg = error_of([&] {
    reg.create<romopt::control::Controller>("/nowhere/romopt_x.so", nlohmann::json::object(), "e.json:/controller");
  });
  EXPECT_THAT(msg, HasSubstr("/nowhere/romopt_x.so"));
  EXPECT_THAT(msg, HasSubstr("not found"));
}

TEST(Registry, OptionsAreValidatedBeforeCreation) {
  Registry reg;
  reg.load_search_path({kFixtures + "/good"});
  const std::string msg = error_of([&] {
    reg.create<romopt::control::Controller>("fixture_good", {{"value", "x"}, {"bogus", 1}}, "e.json:/controller");
  });
  EXPECT_THAT(msg, HasSubstr("e.json:/controller/options/value: expected a number, got \"x\""));
  EXPECT_THAT(msg, HasSubstr("e.json:/controller/options/bogus: unknown option"));
}

TEST(Registry, DefaultSearchPathIncludesTheEnvironment) {
  setenv("ROMOPT_PLUGIN_PATH", (kFixtures + "/good:" + kFixtures + "/throwing").c_str(), 1);
  auto path = Registry::default_search_path();
  unsetenv("ROMOPT_PLUGIN_PATH");
  int found = 0;
  for (const auto& p : path) found += p.find("fixtures/good") != std::string::npos || p.find("fixtures/throwing") != std::string::npos;
  EXPECT_EQ(found, 2);
}
