#pragma once
// Locating the shared real data sets for tests: MOTH_DATA_DIR, else the build's default
// (../shared/data beside the repository). Tests that need it call MOTH_REQUIRE_DATA(sub) first,
// which skips the test with a message when the folder is absent.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace moth::test {

inline std::filesystem::path data_dir() {
  if (const char* env = std::getenv("MOTH_DATA_DIR"); env != nullptr && *env != '\0') {
    return std::filesystem::path(env);
  }
  return std::filesystem::path(MOTH_DEFAULT_DATA_DIR);
}

}  // namespace moth::test

/// Skips the current test unless `data_dir()/sub` exists; defines `data_path` for the test body.
#define MOTH_REQUIRE_DATA(sub)                                                                 \
  const std::filesystem::path data_path = ::moth::test::data_dir() / (sub);                   \
  if (!std::filesystem::exists(data_path)) {                                                   \
    GTEST_SKIP() << "data set not found at " << data_path.string()                             \
                 << " (set MOTH_DATA_DIR to the shared data folder)";                          \
  }
