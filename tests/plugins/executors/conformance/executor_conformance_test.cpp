// Conformance of every executor plugin found on the plugin path (in-tree: serial, processes, also
// with 1 to 3 workers, mpi as one rank without a launcher): results in input order, a throwing job becomes
// a failed result with its message, outputs bit for bit those of the job run in process
// (doubles, NaN, ±inf, −0 included), large payloads, empty input, repeated map() calls, options.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <thread>

#include "romopt/common/error.h"
#include "romopt/exec/executor.h"
#include "romopt/plugin/registry.h"

namespace {

using nlohmann::json;
using romopt::exec::Executor;
using romopt::exec::JobResult;

struct Case {
  std::string plugin;
  json options;
  std::string label;
};

/// Every executor plugin on the plugin path with its default options (a new plugin is tested
/// by putting it there), and processes with 1, 2 and 3 workers.
std::vector<Case> cases() {
  std::vector<Case> c;
  for (const auto& name : romopt::plugin::Registry::global().names("executor")) {
    c.push_back({name, json::object(), name + "_default"});
    if (name == "processes")
      for (int w : {1, 2, 3}) c.push_back({name, {{"workers", w}}, name + "_" + std::to_string(w)});
  }
  return c;
}

class ExecutorConformance : public ::testing::TestWithParam<Case> {
 protected:
  std::shared_ptr<Executor> make() {
    return romopt::plugin::Registry::global().create<Executor>(GetParam().plugin, GetParam().options, "test:/executor");
  }
};

std::vector<json> range(int n) {
  std::vector<json> v;
  for (int i = 0; i < n; ++i) v.push_back({{"i", i}});
  return v;
}

/// Arithmetic whose result is sensitive to every bit of the input.
double chaotic(double x, int steps) {
  for (int k = 0; k < steps; ++k) x = 3.9 * x * (1 - x);
  return x;
}

TEST_P(ExecutorConformance, ListsItselfAndHasWorkers) {
  auto e = make();
  EXPECT_GE(e->workers(), 1);
  EXPECT_TRUE(e->is_root());  // no launcher: the only rank
  if (GetParam().options.contains("workers")) {
    EXPECT_EQ(e->workers(), GetParam().options["workers"].get<int>());
  }
}

TEST_P(ExecutorConformance, ResultsComeBackInInputOrder) {
  auto e = make();
  // later inputs finish first where jobs run side by side
  const auto r = e->map(range(12), [](const json& in) {
    const int i = in.at("i").get<int>();
    std::this_thread::sleep_for(std::chrono::milliseconds(2 * (12 - i)));
    return json{{"i", i}, {"square", i * i}};
  });
  ASSERT_EQ(r.size(), 12u);
  for (int i = 0; i < 12; ++i) {
    ASSERT_TRUE(r[i].ok) << r[i].error;
    EXPECT_EQ(r[i].output["i"], i);
    EXPECT_EQ(r[i].output["square"], i * i);
  }
}

TEST_P(ExecutorConformance, AThrowingJobBecomesAFailureWithItsMessage) {
  auto e = make();
  const auto r = e->map(range(7), [](const json& in) -> json {
    const int i = in.at("i").get<int>();
    if (i % 3 == 1) throw std::runtime_error("job " + std::to_string(i) + " is unlucky");
    if (i == 5) throw 42;  // not a std::exception
    return i;
  });
  ASSERT_EQ(r.size(), 7u);
  for (int i = 0; i < 7; ++i) {
    if (i % 3 == 1) {
      EXPECT_FALSE(r[i].ok);
      EXPECT_NE(r[i].error.find("job " + std::to_string(i) + " is unlucky"), std::string::npos) << r[i].error;
    } else if (i == 5) {
      EXPECT_FALSE(r[i].ok);
      EXPECT_FALSE(r[i].error.empty());
    } else {
      ASSERT_TRUE(r[i].ok) << r[i].error;
      EXPECT_EQ(r[i].output, i);
    }
  }
  // the executor is still usable
  const auto again = e->map(range(3), [](const json& in) { return in.at("i"); });
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(again[i].ok && again[i].output == i);
}

TEST_P(ExecutorConformance, OutputsAreBitForBitThoseOfTheJobInProcess) {
  auto e = make();
  const double captured = 0.1 + 0.2;  // the job sees what the caller captured before map()
  auto job = [captured](const json& in) {
    const int i = in.at("i").get<int>();
    const double x = in.at("x").get<double>();
    json out = {{"y", chaotic(x, 200 + i)}, {"captured", captured}, {"tiny", 5e-324}, {"neg_zero", -0.0},
                {"big", std::numeric_limits<double>::max()}, {"third", 1.0 / 3.0}};
    out["inf"] = std::numeric_limits<double>::infinity();
    out["nan"] = std::numeric_limits<double>::quiet_NaN();
    return out;
  };
  std::vector<json> in;
  for (int i = 0; i < 6; ++i) in.push_back({{"i", i}, {"x", 0.123456789 + 1e-3 * i}});
  const auto r1 = e->map(in, job);
  const auto r2 = e->map(in, job);
  ASSERT_EQ(r1.size(), in.size());
  auto bits = [](double d) {
    std::uint64_t b;
    std::memcpy(&b, &d, sizeof b);
    return b;
  };
  for (std::size_t i = 0; i < in.size(); ++i) {
    ASSERT_TRUE(r1[i].ok) << r1[i].error;
    ASSERT_TRUE(r2[i].ok) << r2[i].error;
    const json ref = job(in[i]);
    for (const char* k : {"y", "captured", "tiny", "neg_zero", "big", "third", "inf", "nan"}) {
      EXPECT_EQ(bits(r1[i].output.at(k).get<double>()), bits(ref.at(k).get<double>())) << k;
      EXPECT_EQ(bits(r2[i].output.at(k).get<double>()), bits(ref.at(k).get<double>())) << k;
    }
  }
}

TEST_P(ExecutorConformance, LargePayloadsTravel) {
  auto e = make();
  std::vector<double> v(100000);  // 800 kB per frame, far above a socket buffer
  for (std::size_t k = 0; k < v.size(); ++k) v[k] = std::sin(static_cast<double>(k));
  std::vector<json> in = {{{"v", v}, {"scale", 2.0}}, {{"v", v}, {"scale", -1.0}}, {{"v", v}, {"scale", 0.5}}};
  const auto r = e->map(in, [](const json& j) {
    std::vector<double> x = j.at("v").get<std::vector<double>>();
    for (auto& a : x) a *= j.at("scale").get<double>();
    return json(x);
  });
  ASSERT_EQ(r.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    ASSERT_TRUE(r[i].ok) << r[i].error;
    const auto x = r[i].output.get<std::vector<double>>();
    ASSERT_EQ(x.size(), v.size());
    const double s = in[i]["scale"].get<double>();
    for (std::size_t k = 0; k < v.size(); k += 997) EXPECT_EQ(x[k], v[k] * s);
  }
}

TEST_P(ExecutorConformance, EmptyInputAndMoreWorkersThanJobs) {
  auto e = make();
  EXPECT_TRUE(e->map({}, [](const json& j) { return j; }).empty());
  const auto r = e->map(range(1), [](const json& j) { return j; });
  ASSERT_EQ(r.size(), 1u);
  EXPECT_TRUE(r[0].ok);
  EXPECT_EQ(r[0].output["i"], 0);
}

INSTANTIATE_TEST_SUITE_P(Plugins, ExecutorConformance, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<Case>& i) { return i.param.label; });

TEST(ExecutorPlugins, TheThreeAreInstalled) {
  auto& reg = romopt::plugin::Registry::global();
  EXPECT_TRUE(reg.has("executor", "serial"));
  EXPECT_TRUE(reg.has("executor", "processes"));
  EXPECT_TRUE(reg.has("executor", "mpi"));
}

TEST(ExecutorPlugins, BadOptionsAreNamedByPointer) {
  auto& reg = romopt::plugin::Registry::global();
  try {
    reg.create<Executor>("processes", {{"workers", -1}}, "exp.json:/executor");
    FAIL() << "no error";
  } catch (const romopt::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("exp.json:/executor/options/workers"), std::string::npos) << e.what();
  }
  try {
    reg.create<Executor>("processes", {{"threads", 2}}, "exp.json:/executor");
    FAIL() << "no error";
  } catch (const romopt::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("exp.json:/executor/options/threads"), std::string::npos) << e.what();
  }
  try {
    reg.create<Executor>("threads", json::object(), "exp.json:/executor");
    FAIL() << "no error";
  } catch (const romopt::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("exp.json:/executor/plugin"), std::string::npos) << e.what();
  }
}

}  // namespace
