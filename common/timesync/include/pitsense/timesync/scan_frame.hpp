// Pure builders for the LiDAR messages (no codec types here; see scanframe_from_cola.hpp).
//  - Ranges: metres = (raw · scale_factor + scale_offset) / 1000; raw 0 and 1 are SICK's
//    "no echo / invalid" and become NaN.
//  - Angles: SICK device angles have 90° straight ahead (LMS5xx −5°…185°, LMS1xx −45°…225°);
//    the sensor frame lidar_<id> has x forward, so angle_rad = (angle_deg − 90°)·π/180.
//  - LaserScan = first echo of a ScanFrame, same stamp (first beam), time_increment = beam Δt.
#pragma once

#include <cstdint>

#include "pitsense/msgs/msgs.hpp"

namespace pitsense::timesync {

/// Offset from SICK device angles to the sensor frame [deg] (90° = straight ahead).
inline constexpr double kSickAngleToSensorDeg = -90.0;

/// Range [m] of one raw SICK value; NaN for raw 0/1.
float range_m_from_raw(uint16_t raw, float scale_factor, float scale_offset_mm);

/// sensor_msgs/LaserScan of the first echo.
msg::LaserScan laser_scan_from_frame(const msg::ScanFrame& f);

}  // namespace pitsense::timesync
