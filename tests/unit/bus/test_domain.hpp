// A DDS domain id per test (from the test name) so that ctest -j runs tests side by side.
#pragma once
#include <gtest/gtest.h>

#include <cstdint>
#include <functional>
#include <string>

namespace pitsense::bus::testing {
/// Domain in [base, base + span) derived from the running test's full name.
inline int32_t test_domain(int32_t base = 1, int32_t span = 100) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = std::string(info->test_suite_name()) + "." + info->name();
  return base + static_cast<int32_t>(std::hash<std::string>{}(name) % static_cast<size_t>(span));
}
}  // namespace pitsense::bus::testing
