// The mpi executor: `mpirun --allow-run-as-root --oversubscribe -n 2 romopt run` on the quick
// five-link model_optimization experiment (at 4 knots, 2 iterations) ends with the θ of a serial run, bit for
// bit; so does the mpi executor without a launcher (one rank) and under `mpirun -n 1`. Only rank 0
// writes and prints: one result folder, one "wrote" line, no scratch folder left behind.
#include <gtest/gtest.h>

#include <filesystem>

#include "../study_runner.h"

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

std::string mpirun(int n) {
  return std::string(ROMOPT_MPIEXEC) + " --allow-run-as-root --oversubscribe -n " + std::to_string(n);
}

int count(const std::string& s, const std::string& what) {
  int c = 0;
  for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++c;
  return c;
}

TEST(MpiExecutorStudy, SameThetaAsSerialWithOneAndTwoRanks) {
  json serial, one, ranks1, ranks2;
  auto r = romopt::test::run_quick("serial", 2, {{"plugin", "serial"}}, serial);
  ASSERT_EQ(r.code, 0) << r.out;
  r = romopt::test::run_quick("mpi_no_launcher", 2, {{"plugin", "mpi"}}, one);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(one["executor"]["workers"], 1);
  r = romopt::test::run_quick("mpi_1", 2, {{"plugin", "mpi"}}, ranks1, mpirun(1));
  ASSERT_EQ(r.code, 0) << r.out;
  auto scratch = [] {
    int n = 0;
    for (const auto& e : fs::directory_iterator(fs::temp_directory_path()))
      if (e.path().filename().string().rfind("romopt-rank-", 0) == 0) ++n;
    return n;
  };
  const int scratch_before = scratch();
  r = romopt::test::run_quick("mpi_2", 2, {{"plugin", "mpi"}}, ranks2, mpirun(2), /*quiet=*/false);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(ranks2["executor"]["workers"], 2);
  EXPECT_EQ(count(r.out, "romopt: wrote"), 1) << r.out;         // rank 1 is silent
  EXPECT_EQ(count(r.out, "romopt: running study"), 1) << r.out;
  EXPECT_EQ(scratch(), scratch_before);                          // rank 1's scratch folder is gone
  for (const auto& e : fs::directory_iterator(romopt::test::temp_dir()))
    EXPECT_EQ(e.path().filename().string().find(".partial-"), std::string::npos) << e.path();

  EXPECT_EQ(one["theta"], serial["theta"]);
  EXPECT_EQ(ranks1["theta"], serial["theta"]);
  EXPECT_EQ(ranks2["theta"], serial["theta"]);
  for (std::size_t k = 0; k < 2; ++k) EXPECT_EQ(ranks2["history"][k]["costs"], serial["history"][k]["costs"]);
}

}  // namespace
