// Test-only file reading (tests may do I/O; the codec library may not).
#pragma once

#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace codec_test {
inline std::string read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}
inline std::vector<uint8_t> read_bytes(const std::string& path) {
  const auto s = read_file(path);
  return {s.begin(), s.end()};
}
inline std::string fixture(const std::string& rel) { return std::string(PITSENSE_FIXTURES_DIR) + "/" + rel; }
}  // namespace codec_test
