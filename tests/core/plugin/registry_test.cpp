// The plugin registry: loading, creating, and the errors of deliberately broken plugins.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "romopt/common/error.h"
#include "romopt/control/controller.h"
#include "romopt/plugin/registry.h"

using romopt::InputError;
using romopt::plugin::Registry;
using ::testing::HasSubstr;
using ::testing::Not;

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
  EXPECT_THAT(d.file, HasSubstr("romopt_controller_fixture_good.so"));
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
    reg.load_file(kFixtures + "/good/romopt_controller_fixture_good.so");
    c = reg.create<romopt::control::Controller>("fixture_good", {{"period", 0.5}});
  }  // the registry (and its handle) is gone; the object's handle keeps the code mapped
  EXPECT_DOUBLE_EQ(c->period(), 0.5);
  c.reset();
}

TEST(Registry, LoadingTheSameFileTwiceIsANoOp) {
  Registry reg;
  reg.load_file(kFixtures + "/good/romopt_controller_fixture_good.so");
  EXPECT_EQ(reg.load_file(kFixtures + "/good/romopt_controller_fixture_good.so"), "fixture_good");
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
      error_of([&] { reg.load_file(kFixtures + "/wrong_api/romopt_controller_fixture_wrong_api.so"); });
  EXPECT_THAT(msg, HasSubstr("romopt_controller_fixture_wrong_api.so"));
  EXPECT_THAT(msg, HasSubstr("got 999, expected " + std::to_string(ROMOPT_PLUGIN_API_VERSION)));
  EXPECT_THAT(msg, HasSubstr("rebuild"));
}

TEST(Registry, AnotherInterfaceVersionNamesEachKindWithGotAndExpected) {
  Registry reg;
  const std::string msg = error_of(
      [&] { reg.load_file(kFixtures + "/wrong_interface/romopt_controller_fixture_wrong_interface.so"); });
  const auto basis = romopt::plugin::interface_version("basis");
  const auto executor = romopt::plugin::interface_version("executor");
  EXPECT_THAT(msg, HasSubstr("wrong_interface/romopt_controller_fixture_wrong_interface.so: "
                             "plugin 'fixture_wrong_interface' of kind controller: "
                             "interface version mismatch: "));
  EXPECT_THAT(msg, HasSubstr("kind basis: got " + std::to_string(basis + 1) + ", expected " +
                             std::to_string(basis)));
  EXPECT_THAT(msg, HasSubstr("kind executor: got none, expected " + std::to_string(executor)));
  EXPECT_THAT(msg, Not(HasSubstr("kind controller: got")));  // the kinds that match are not listed
  EXPECT_THAT(msg, HasSubstr("rebuild the plugin against this romopt's headers"));
  EXPECT_TRUE(reg.list().empty());
}

TEST(Registry, APluginBuiltWithAnotherEigenAlignmentIsRefusedNamingTheFields) {
  Registry reg;
  const std::string msg =
      error_of([&] { reg.load_file(kFixtures + "/wrong_abi/romopt_controller_fixture_wrong_abi.so"); });
  EXPECT_THAT(msg, HasSubstr("wrong_abi/romopt_controller_fixture_wrong_abi.so: plugin "
                             "'fixture_wrong_abi' of kind controller: ABI mismatch: "));
  EXPECT_THAT(msg, HasSubstr("eigen_max_align_bytes: got 128, expected " ROMOPT_PLUGIN_STR(
                                 EIGEN_MAX_ALIGN_BYTES)));
  EXPECT_THAT(msg, HasSubstr("eigen_max_static_align_bytes: got 128, expected " ROMOPT_PLUGIN_STR(
                                 EIGEN_MAX_STATIC_ALIGN_BYTES)));
  EXPECT_THAT(msg, Not(HasSubstr("compiler: got")));  // only the fields that differ
  EXPECT_THAT(msg, HasSubstr(std::string("romopt: '") + romopt::plugin::abi_tag() + "'"));
  EXPECT_TRUE(reg.list().empty());
}

TEST(Registry, TheAbiTagNamesCompilerStandardLibraryJsonAndEigenAlignment) {
  const std::string tag = romopt::plugin::abi_tag();
  EXPECT_EQ(tag, ROMOPT_PLUGIN_ABI_TAG);  // romopt_core and a plugin built like this test agree
  for (const char* field : {"compiler=", "stdlib=", "nlohmann_json=", "json_diagnostics=", "eigen=",
                            "eigen_max_align_bytes=", "eigen_max_static_align_bytes="})
    EXPECT_THAT(tag, HasSubstr(field));
#ifdef _GLIBCXX_RELEASE
  EXPECT_THAT(tag, HasSubstr("cxx11_abi=" ROMOPT_PLUGIN_STR(_GLIBCXX_USE_CXX11_ABI)));
#endif
}

TEST(Registry, AnUnknownKindInTheEntryListsTheKnownOnes) {
  Registry reg;
  const std::string msg = error_of(
      [&] { reg.load_file(kFixtures + "/unknown_kind/romopt_gizmo_fixture_unknown_kind.so"); });
  EXPECT_THAT(msg, HasSubstr("romopt_gizmo_fixture_unknown_kind.so: plugin 'fixture_unknown_kind' "
                             "of kind gizmo: unknown kind (one of: robot, basis, nlp_solver, "
                             "qp_solver, simulator, controller, executor)"));
}

TEST(Registry, AFileNameThatDoesNotMatchTheEntryIsRefused) {
  for (const std::string f : {"/renamed/romopt_controller_fixture_renamed.so",
                              "/wrong_kind_file/romopt_basis_fixture_good.so"}) {
    Registry reg;
    const std::string msg = error_of([&] { reg.load_file(kFixtures + f); });
    EXPECT_THAT(msg, HasSubstr(f + ": plugin 'fixture_good' of kind controller: the file name does "
                                   "not match the entry: expected romopt_controller_fixture_good.so"));
    EXPECT_TRUE(reg.list().empty()) << f;
  }
}

TEST(Registry, AnEntryKindThatNoFactoryProvidesIsRefused) {
  Registry reg;
  const std::string msg =
      error_of([&] { reg.load_file(kFixtures + "/mislabelled/romopt_basis_fixture_mislabelled.so"); });
  EXPECT_THAT(msg, HasSubstr("romopt_basis_fixture_mislabelled.so: plugin 'fixture_mislabelled' "
                             "declares kind basis in ROMOPT_PLUGIN(...) but registers factories of "
                             "kind controller only"));
  EXPECT_TRUE(reg.list().empty());
}

TEST(Registry, APluginNamedByPathMustProvideTheKindAskedFor) {
  Registry reg;
  const std::string f = kFixtures + "/good/romopt_controller_fixture_good.so";
  const std::string msg =
      error_of([&] { reg.create_untyped("basis", f, nlohmann::json::object(), "exp.json:/basis"); });
  EXPECT_THAT(msg, HasSubstr("exp.json:/basis/plugin: " + f +
                             ": plugin 'fixture_good' provides controller, not the basis asked for here"));
}

TEST(Registry, EveryBuiltPluginPassesTheChecksAndIsNamedAfterItsEntry) {
  Registry reg;
  reg.load_search_path({ROMOPT_BUILD_PLUGIN_DIR});
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(ROMOPT_BUILD_PLUGIN_DIR)) {
    if (e.path().extension() != ".so") continue;
    ++files;
    const std::string canon = std::filesystem::canonical(e.path()).string();
    bool named_after_its_entry = false;
    for (const auto& d : reg.list())
      if (d.file == canon && romopt::plugin::plugin_file_name(d.kind, d.name) == e.path().filename())
        named_after_its_entry = true;
    EXPECT_TRUE(named_after_its_entry) << e.path();
  }
  EXPECT_GT(files, 0);
}

TEST(Registry, ThrowingFactoryReportsItsMessage) {
  Registry reg;
  reg.load_search_path({kFixtures + "/throwing"});
  const std::string msg = error_of([&] {
    reg.create<romopt::control::Controller>("fixture_throwing", nlohmann::json::object(), "exp.json:/controller");
  });
  EXPECT_THAT(msg, HasSubstr("factory threw: boom: the fixture refuses to start"));
  EXPECT_THAT(msg, HasSubstr("romopt_controller_fixture_throwing.so"));
  EXPECT_THAT(msg, HasSubstr("exp.json:/controller"));
}

TEST(Registry, AnOptionOutOfItsDeclaredRangeIsBadInputNamingItsPointer) {
  Registry reg;
  reg.load_search_path({kFixtures + "/good"});
  const std::string msg = error_of([&] {
    reg.create<romopt::control::Controller>("fixture_good", {{"period", -0.001}}, "exp.json:/controller");
  });
  EXPECT_THAT(msg, HasSubstr("exp.json:/controller/options/period: must be > 0, got -0.001"));
  EXPECT_EQ(reg.descriptor("controller", "fixture_good").options[1].range.str(), "> 0");
}

TEST(Registry, ADefaultOutsideItsDeclaredRangeStopsThePluginRegistering) {
  Registry reg;
  const std::string msg = error_of([&] { reg.load_search_path({kFixtures + "/bad_default"}); });
  EXPECT_THAT(msg, HasSubstr("romopt_controller_fixture_bad_default.so"));
  EXPECT_THAT(msg, HasSubstr("plugin 'fixture_bad_default' failed to register: option gain: the declared "
                             "default is invalid: must be > 0, got -1.0"));
  EXPECT_FALSE(reg.has("controller", "fixture_bad_default"));
}

TEST(Registry, DuplicateNameNamesBothFiles) {
  Registry reg;
  const std::string msg =
      error_of([&] { reg.load_search_path({kFixtures + "/dup/a", kFixtures + "/dup/b"}); });
  EXPECT_THAT(msg, HasSubstr("duplicate plugin name 'fixture_dup'"));
  EXPECT_THAT(msg, HasSubstr("dup/a/romopt_controller_fixture_dup.so"));
  EXPECT_THAT(msg, HasSubstr("dup/b/romopt_controller_fixture_dup.so"));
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
  auto c = reg.create<romopt::control::Controller>(kFixtures + "/good/romopt_controller_fixture_good.so");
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
