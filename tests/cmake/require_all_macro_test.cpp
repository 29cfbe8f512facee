// ROMOPT_SKIP_MISSING (tests/support/romopt_require.h) skips a test for a missing dependency in a
// user's build and fails it in one configured with ROMOPT_REQUIRE_ALL=ON (CI).
#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include "romopt_require.h"

namespace {

void needs_something_missing() { ROMOPT_SKIP_MISSING("libsomething (apt-get install libsomething-dev)") << "check skipped"; }

TEST(RequireAll, AMissingDependencySkipsOrFailsAsConfigured) {
  ::testing::TestPartResultArray results;
  {
    ::testing::ScopedFakeTestPartResultReporter reporter(
        ::testing::ScopedFakeTestPartResultReporter::INTERCEPT_ONLY_CURRENT_THREAD, &results);
    needs_something_missing();
  }
  ASSERT_EQ(results.size(), 1);
  const ::testing::TestPartResult& r = results.GetTestPartResult(0);
  EXPECT_NE(std::string(r.message()).find("missing libsomething (apt-get install libsomething-dev). check skipped"),
            std::string::npos)
      << r.message();
#if ROMOPT_REQUIRE_ALL
  EXPECT_TRUE(r.fatally_failed()) << "with ROMOPT_REQUIRE_ALL a missing dependency fails the test";
  EXPECT_NE(std::string(r.message()).find("ROMOPT_REQUIRE_ALL"), std::string::npos) << r.message();
#else
  EXPECT_TRUE(r.skipped()) << "without ROMOPT_REQUIRE_ALL a missing dependency skips the test";
#endif
}

}  // namespace
