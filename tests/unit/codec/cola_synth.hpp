// Synthetic LMDscandata builders for tests (multi-echo has no public recording).
#pragma once

#include <string>

#include "pitsense/codec/cola.hpp"

namespace codec_test {

/// A 5-echo LMS5xx-like scan: DIST1..DIST5 (16 bit) and RSSI1..RSSI5 (8 bit), `beams` each,
/// every optional block present when `all_blocks`.
inline pitsense::codec::cola::ScanData multi_echo_scan(int beams = 1141, bool all_blocks = true) {
  using namespace pitsense::codec::cola;
  ScanData s;
  s.version = 1;
  s.device_number = 1;
  s.serial_number = 18110550;
  s.device_status = {0, 0};
  s.telegram_counter = 65535;
  s.scan_counter = 4242;
  s.time_since_startup_us = 4101310801u;
  s.time_of_transmission_us = 4101351654u;
  s.digital_input_status = {0, 1};
  s.digital_output_status = {0x3C, 0};
  s.scan_frequency_x100_hz = 5000;
  s.measurement_frequency_x100_hz = 540;
  s.encoders = {{123456u, 7}};
  for (int e = 1; e <= 5; ++e) {
    Channel d;
    d.name = "DIST" + std::to_string(e);
    d.bits = 16;
    d.scale_factor = e == 1 ? 1.0f : 2.0f;
    d.scale_offset = e == 5 ? -0.5f : 0.0f;
    d.start_angle_1e4deg = -50000;
    d.angular_step_1e4deg = 3333;
    for (int i = 0; i < beams; ++i) d.values.push_back(static_cast<uint16_t>((i * 37 + e * 1000) % 65536));
    d.values[0] = 0;  // reserved "invalid"
    d.values[1] = 1;
    s.channels.push_back(d);
  }
  for (int e = 1; e <= 5; ++e) {
    Channel r;
    r.name = "RSSI" + std::to_string(e);
    r.bits = 8;
    r.start_angle_1e4deg = -50000;
    r.angular_step_1e4deg = 3333;
    for (int i = 0; i < beams; ++i) r.values.push_back(static_cast<uint16_t>((i + e * 11) % 256));
    s.channels.push_back(r);
  }
  if (all_blocks) {
    s.position = PositionBlock{1.5f, -2.25f, 3.0f, 0.0f, 90.0f, -45.0f, 3, 1};
    s.name = "left lidar";
    s.comment = "pit 3 shovel";
    s.time = TimeBlock{2026, 12, 13, 10, 5, 59, 999999};
    s.event = EventBlock{"FDIN", 77u, 4101310000u, -12345};
  }
  return s;
}

}  // namespace codec_test
