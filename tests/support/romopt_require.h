#pragma once
// Skips for a missing optional dependency (a library, a plugin, a file a test reads) that CI turns
// into failures. Every test is compiled with ROMOPT_REQUIRE_ALL=0 or 1 (tests/CMakeLists.txt,
// from the CMake option of that name, which .ci/run turns on): a user's build without, say, DART
// skips the DART cross-check; CI's fails it, so a dependency that goes missing cannot leave the
// suite green. Skips that are not about something missing (a solver that does not claim a problem
// class, a robot without loop closures) stay GTEST_SKIP.
//
//   if (!have_thing()) ROMOPT_SKIP_MISSING("DART (apt-get install libdart-dev)");
#include <gtest/gtest.h>

#ifndef ROMOPT_REQUIRE_ALL
#error "ROMOPT_REQUIRE_ALL must be defined (0 or 1) by romopt_add_test"
#endif

#if ROMOPT_REQUIRE_ALL
#define ROMOPT_SKIP_MISSING(what) GTEST_FAIL() << "ROMOPT_REQUIRE_ALL: missing " << what << ". "
#else
#define ROMOPT_SKIP_MISSING(what) GTEST_SKIP() << "missing " << what << ". "
#endif
