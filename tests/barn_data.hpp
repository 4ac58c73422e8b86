// Where tests find the BARN worlds (../shared/barn beside the repository, never copied into it)
// and the one way a test that needs them skips when they are absent: DDPNAV_REQUIRE_BARN() as the
// test's first statement. DDPNAV_TEST_BARN_DIR overrides the configured folder, e.g. an empty one
// to check that every BARN-dependent test skips rather than fails.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace ddpnav::test {

inline std::string barn_data_dir() {
  const char* override_dir = std::getenv("DDPNAV_TEST_BARN_DIR");
  return override_dir && *override_dir ? override_dir : DDPNAV_BARN_DIR;
}

/// The plain-text copy the tests read: worlds/, paths/, gazebo/, summary.csv.
inline bool barn_data_present() {
  const std::filesystem::path dir = barn_data_dir();
  return std::filesystem::exists(dir / "worlds" / "world_0.txt") && std::filesystem::exists(dir / "summary.csv");
}

}  // namespace ddpnav::test

#define DDPNAV_REQUIRE_BARN()                                                                                    \
  do {                                                                                                           \
    if (!::ddpnav::test::barn_data_present())                                                                    \
      GTEST_SKIP() << "BARN data not found under " << ::ddpnav::test::barn_data_dir()                           \
                   << " (the plain-text copy: -DDDPNAV_BARN_DIR=... or DDPNAV_TEST_BARN_DIR)";                  \
  } while (0)
