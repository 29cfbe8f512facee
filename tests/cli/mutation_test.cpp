// `romopt validate` and `romopt run` agree on bad input: the shipped experiments, each mutated at
// one value (a wrong type, an out-of-range number, a removed key, null), seeded. Validate must
// answer every mutation with "valid" or an InputError (exit 2), never another failure; what it
// accepts, run's front door (study::check_experiment, which run::run_experiment calls before it
// creates the executor, the result folder or anything else) must accept too; and the real
// binaries, on a sample, give the verdict found in-process: validate exits 0 or 2, run exits 2 on
// a rejected one before writing anything.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "cli_runner.h"
#include "romopt/common/error.h"
#include "romopt/experiment/experiment.h"
#include "romopt/io/json_file.h"
#include "romopt/study/study.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct Base {
  std::string file;
  json j;
  std::vector<json::json_pointer> pointers;  ///< every value below the root
};

void collect(const json& j, const json::json_pointer& at, std::vector<json::json_pointer>& out) {
  if (j.is_object())
    for (auto it = j.begin(); it != j.end(); ++it) {
      out.push_back(at / it.key());
      collect(*it, at / it.key(), out);
    }
  else if (j.is_array())
    for (std::size_t i = 0; i < j.size(); ++i) {
      out.push_back(at / i);
      collect(j[i], at / i, out);
    }
}

enum class Kind { kWrongType, kOutOfRange, kRemoved, kNull };

struct Mutation {
  const Base* base;
  json::json_pointer at;
  std::string what;  ///< e.g. "= 1e+300"
  json j;
};

Mutation mutate(const Base& b, std::mt19937_64& rng) {
  Mutation m{&b, b.pointers[rng() % b.pointers.size()], "", b.j};
  json& v = m.j[m.at];
  std::vector<Kind> kinds = {Kind::kWrongType, Kind::kRemoved, Kind::kNull};
  if (v.is_number()) kinds.push_back(Kind::kOutOfRange), kinds.push_back(Kind::kOutOfRange);
  switch (kinds[rng() % kinds.size()]) {
    case Kind::kWrongType:
      v = v.is_number() ? json("x") : v.is_string() ? json(7) : v.is_boolean() ? json(1) : json(true);
      m.what = "= " + v.dump();
      break;
    case Kind::kOutOfRange: {
      const double x = v.get<double>();
      const std::vector<json> c = {1e300, -1e300, 1e308, -1, 0, x * 1e3, -x};
      v = c[rng() % c.size()];
      m.what = "= " + v.dump();
      break;
    }
    case Kind::kRemoved: {
      json& parent = m.j[m.at.parent_pointer()];
      if (parent.is_object()) parent.erase(m.at.back());
      else parent.erase(std::stoul(m.at.back()));
      m.what = "removed";
      break;
    }
    case Kind::kNull:
      v = nullptr;
      m.what = "= null";
      break;
  }
  return m;
}

enum class Verdict { kValid, kBadInput, kOtherFailure };

struct Answer {
  Verdict verdict;
  std::string message;
};

/// `f` run: valid, an InputError, or anything else (a crash of the front door).
template <class F>
Answer answer(F f) {
  try {
    f();
    return {Verdict::kValid, ""};
  } catch (const romopt::InputError& e) {
    return {Verdict::kBadInput, e.what()};
  } catch (const std::exception& e) {
    return {Verdict::kOtherFailure, e.what()};
  }
}

/// cmd_validate's path: the file parsed, then the study's check.
Answer validate(const std::string& text, const std::string& file) {
  return answer([&] { romopt::study::check_experiment(romopt::study::parse_experiment(text, file)); });
}

std::vector<Base> shipped_experiments() {
  std::vector<Base> out;
  for (const auto& e : fs::directory_iterator(fs::path(ROMOPT_SOURCE_DIR) / "experiments")) {
    if (e.path().extension() != ".json") continue;
    Base b{e.path().string(), romopt::io::read_json_file(e.path().string()), {}};
    collect(b.j, json::json_pointer(), b.pointers);
    out.push_back(std::move(b));
  }
  std::sort(out.begin(), out.end(), [](const Base& a, const Base& b) { return a.file < b.file; });
  return out;
}

TEST(ValidateMutations, ValidateAndRunAgreeOnOneValueMutationsOfTheShippedExperiments) {
  const auto t0 = std::chrono::steady_clock::now();
  // relative ROM files (models/...) resolve from the source folder, as for a user of the repository
  fs::current_path(ROMOPT_SOURCE_DIR);
  std::vector<Base> all = shipped_experiments();
  ASSERT_GE(all.size(), 40u);
  // The bases: the shipped experiments valid as they are. Those naming a ROM file that an earlier
  // run writes (results/...) are refused until it exists, as run refuses them.
  std::vector<Base> bases;
  for (auto& b : all) {
    const Answer a = validate(b.j.dump(), b.file);
    ASSERT_NE(a.verdict, Verdict::kOtherFailure) << b.file << ": " << a.message;
    if (a.verdict == Verdict::kValid) bases.push_back(std::move(b));
    else EXPECT_NE(a.message.find("not found"), std::string::npos) << b.file << " is not valid: " << a.message;
  }
  ASSERT_GE(bases.size(), 30u) << "shipped experiments valid as they are";

  constexpr int kMutations = 300;
  std::mt19937_64 rng(24);
  int accepted = 0, rejected = 0, check_rejected = 0;
  std::vector<Mutation> sample_accepted, sample_rejected;  // for the CLI
  std::map<std::string, int> by_study;
  const bool log = std::getenv("ROMOPT_MUTATION_LOG") != nullptr;  // each refusal by a check, to read them
  for (int k = 0; k < kMutations; ++k) {
    const Mutation m = mutate(bases[rng() % bases.size()], rng);
    const std::string text = m.j.dump();
    const std::string what = m.base->file + ": " + m.at.to_string() + " " + m.what;
    const Answer v = validate(text, m.base->file);
    ASSERT_NE(v.verdict, Verdict::kOtherFailure) << what << ": validate failed with " << v.message;
    if (v.verdict == Verdict::kBadInput) {
      ++rejected;
      // the file is named (and, in the message, the JSON pointer)
      EXPECT_NE(v.message.find(fs::path(m.base->file).filename().string()), std::string::npos) << what << ": " << v.message;
      // what validate accepted before the studies declared their checks: parse_experiment alone
      if (answer([&] { romopt::study::parse_experiment(text, m.base->file); }).verdict == Verdict::kValid) {
        ++check_rejected;
        if (log) std::cout << "refused by a study's check: " << what << ": " << v.message << "\n";
      }
      if (sample_rejected.size() < 6 && k % 3 == 0) sample_rejected.push_back(m);
      continue;
    }
    ++accepted;
    ++by_study[m.j.value("study", "?")];
    // run's front door, on a fresh parse as run::run_experiment makes it: the check, then the executor
    const Answer r = answer([&] { romopt::study::start_run(romopt::study::parse_experiment(text, m.base->file)); });
    EXPECT_EQ(r.verdict, Verdict::kValid) << what << ": validate accepts it, run refuses it: " << r.message;
    if (sample_accepted.size() < 4 && k % 5 == 0) sample_accepted.push_back(m);
  }
  std::cout << "mutations: " << kMutations << " of " << bases.size() << " experiments; validate accepts " << accepted
            << ", rejects " << rejected << "; parse_experiment alone (validate without the studies' checks) accepts "
            << accepted + check_rejected << ", rejects " << rejected - check_rejected << "\n";
  // mutations that the declared types let through and a study's check refuses: the checks run
  EXPECT_GT(check_rejected, 0);
  EXPECT_GT(accepted, 0);

  // The binaries (from the source folder, as a user runs the shipped experiments): validate's
  // exit code is the in-process verdict on the same file; run refuses a rejected one with exit 2
  // and leaves no result folder.
  const fs::path dir = romopt::test::temp_dir("romopt_mutation_test_");
  int n = 0, cli_rejected = 0;
  for (const auto* sample : {&sample_accepted, &sample_rejected})
    for (const Mutation& m : *sample) {
      const fs::path file = dir / ("mutation_" + std::to_string(n++) + ".json");
      { std::ofstream(file) << m.j.dump(2); }
      const std::string what = m.base->file + ": " + m.at.to_string() + " " + m.what;
      const Answer expected = validate(m.j.dump(), file.string());
      ASSERT_NE(expected.verdict, Verdict::kOtherFailure) << what << ": " << expected.message;
      const bool valid = expected.verdict == Verdict::kValid;
      const auto v = romopt::test::romopt("validate --quiet " + file.string());
      EXPECT_EQ(v.code, valid ? 0 : 2) << what << "\n" << v.out;
      if (valid) continue;
      ++cli_rejected;
      const fs::path out = dir / ("run_" + std::to_string(n));
      const auto r = romopt::test::romopt("run --quiet " + file.string() + " --out " + out.string());
      EXPECT_EQ(r.code, 2) << what << "\n" << r.out;
      for (const auto& e : fs::directory_iterator(dir))  // neither the result nor a partial one
        EXPECT_NE(e.path().filename().string().rfind(out.filename().string(), 0), 0u) << what << ": " << e.path();
    }
  EXPECT_GE(cli_rejected, 3);
  EXPECT_EQ(n, static_cast<int>(sample_accepted.size() + sample_rejected.size()));
  fs::remove_all(dir);
  std::cout << "accepted by study:";
  for (const auto& [s, c] : by_study) std::cout << " " << s << " " << c;
  std::cout << "\n" << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() << " s\n";
}

/// The examples, each accepted by validate before the studies declared their checks and
/// refused by run (or failing inside a solver), now refused by validate naming the pointer.
TEST(ValidateMutations, TheValuesRunRefusedAreRefusedByValidate) {
  struct Case {
    const char* file;
    const char* pointer;
    json value;
    const char* named;  ///< what the message names
  };
  const std::vector<Case> cases = {
      {"model_optimization_five_link_quick.json", "/settings/step/normalize", 1e300, "/settings/step/normalize"},
      {"model_optimization_five_link_quick.json", "/settings/tasks/stride_length/uniform", 0.25,
       "/settings/tasks/stride_length"},
      {"trajopt_five_link.json", "/settings/lip", json{{"dynamics_order", nullptr}}, "/settings/lip/dynamics_order"},
      {"simulate_cassie_walk.json", "/settings/commands/1/t", true, "/settings/commands/1/t"},
      {"compare_bases_five_link.json", "/settings/configurations/0/lip/trainable", "embedding_only",
       "/settings/configurations/0/lip/trainable"},
      {"trajopt_five_link.json", "/settings/tasks/0/stride_length", 1e308, "/settings/tasks/0/stride_length"},
      {"simulate_cassie_walk.json", "/settings/commands/2/forward_velocity", 1e300,
       "/settings/commands/2/forward_velocity"},
  };
  fs::current_path(ROMOPT_SOURCE_DIR);
  for (const auto& c : cases) {
    const std::string file = std::string(ROMOPT_SOURCE_DIR) + "/experiments/" + c.file;
    json j = romopt::io::read_json_file(file);
    ASSERT_TRUE(j.contains(json::json_pointer(c.pointer).parent_pointer())) << c.file << " " << c.pointer;
    j[json::json_pointer(c.pointer)] = c.value;
    const Answer a = validate(j.dump(), file);
    EXPECT_EQ(a.verdict, Verdict::kBadInput) << c.file << " " << c.pointer << ": " << a.message;
    EXPECT_NE(a.message.find(c.named), std::string::npos) << c.file << " " << c.pointer << ": " << a.message;
  }
}

}  // namespace
