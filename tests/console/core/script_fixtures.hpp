#pragma once
// Test helper shared by the script tests: a script that must parse.
#include <gtest/gtest.h>

#include "console/core/script.hpp"

namespace fogbot::console {

/// Parses a script the test expects to be valid; a parse error fails the test (and gives no steps).
inline Script parse_ok(const char* text) {
  auto result = parse_script(text);
  EXPECT_TRUE(result.ok()) << (result.errors.empty() ? "" : result.errors.front().to_string());
  return result.ok() ? *result.script : Script{};
}

}  // namespace fogbot::console
