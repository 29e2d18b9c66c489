// Paths used by the tests: the repository's checked-in nets and scenarios, and ../shared/data.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

namespace lidarad::testing {

inline std::string repo_path(const std::string& rel) { return std::string(LIDARAD_SOURCE_DIR) + "/" + rel; }
inline std::string net_path(const std::string& name) { return repo_path("networks/nets/" + name + ".net.xml"); }
inline std::string scenario_path(const std::string& name) { return repo_path("scenarios/" + name + ".yaml"); }

/// A fresh temporary directory for one test (removed by the caller if it wants).
inline std::string temp_dir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() / ("lidarad-test-" + std::to_string(::getpid()) + "-" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

/// ../shared/data, or "" when it is missing (tests then fail under CI=true and skip elsewhere).
inline std::string shared_data_dir() {
  const std::string dir = LIDARAD_SHARED_DATA_DIR;
  return std::filesystem::exists(dir) ? dir : "";
}

}  // namespace lidarad::testing

/// Skips (or, under CI=true, fails) a test when ../shared/data is missing.
#define LIDARAD_REQUIRE_SHARED_DATA()                                                              \
  do {                                                                                             \
    if (lidarad::testing::shared_data_dir().empty()) {                                             \
      const char* ci = std::getenv("CI");                                                          \
      if (ci && std::string(ci) == "true") FAIL() << "../shared/data is missing (required in CI)"; \
      GTEST_SKIP() << "../shared/data is missing: skipping (set CI=true to make this a failure)";   \
    }                                                                                              \
  } while (0)
