// OVERVIEW
// The point cloud every algorithm sees: structure of arrays, one entry per point. A swept
// cloud from the assembler is *organized*: `frame` is the index of the LiDAR frame within the
// sweep (per LiDAR, increasing in time) and `beam` the beam index within that frame, so the
// neighbours of a point lie in a small window of nearby (frame, beam) of the same `lidar`.
// Unorganized input (merged, filtered) has `organized == false` and frame/beam are ignored.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace pitsense::cloud {

struct Cloud {
  std::vector<Eigen::Vector3f> xyz;  // [m], site frame
  std::vector<float> intensity;
  std::vector<uint8_t> lidar;        // index of the LiDAR in the sweep config (0, 1, ...)
  std::vector<uint8_t> echo;         // 0 = first echo
  std::vector<uint32_t> frame;       // frame index within the sweep (per lidar)
  std::vector<uint16_t> beam;        // beam index within the frame
  std::vector<float> time_offset;    // [s] relative to the cloud's stamp (sweep start)
  bool organized = false;

  [[nodiscard]] size_t size() const { return xyz.size(); }
  void reserve(size_t n) {
    xyz.reserve(n);
    intensity.reserve(n);
    lidar.reserve(n);
    echo.reserve(n);
    frame.reserve(n);
    beam.reserve(n);
    time_offset.reserve(n);
  }
  /// Every attribute array to n entries (new entries value-initialised).
  void resize(size_t n) {
    xyz.resize(n);
    intensity.resize(n);
    lidar.resize(n);
    echo.resize(n);
    frame.resize(n);
    beam.resize(n);
    time_offset.resize(n);
  }
  void push_back(const Eigen::Vector3f& p, float i, uint8_t l, uint8_t e, uint32_t f, uint16_t b,
                 float t) {
    xyz.push_back(p);
    intensity.push_back(i);
    lidar.push_back(l);
    echo.push_back(e);
    frame.push_back(f);
    beam.push_back(b);
    time_offset.push_back(t);
  }
  /// Keeps the points whose keep[i] is true, in order (all attribute arrays together).
  void filter(const std::vector<bool>& keep);
};

}  // namespace pitsense::cloud
