// Helpers for the simulator tests: small scenes from YAML text.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "pitsense/sim/scene.hpp"

namespace pitsense::sim::test {

/// A minimal valid scene; `objects` and `extra` are spliced in as YAML text. The platform rests
/// at from_deg for start_delay (default 1000 s), i.e. it does not move during short tests.
inline std::string scene_yaml(const std::string& objects, const std::string& lidars,
                              const std::string& extra = "", const std::string& swing =
                                  "{from_deg: -90, to_deg: 90, rate_deg_s: 20, start_delay_s: 1000}") {
  const std::string noise = extra.find("noise:") == std::string::npos ? "noise: false\n" : "";
  return "seed: 5\nduration_s: 2\n" + noise + extra +
         "site:\n  origin: {lat_deg: 38.88, lon_deg: 121.53, alt_m: 10.0}\n  ground_z_m: 0.0\n"
         "objects:\n" + objects +
         "platform:\n  position_m: [0.0, 0.0]\n  swing: " + swing +
         "\n  vibration: {amplitude_deg: 0, amplitude_z_m: 0}\n"
         "lidars:\n" + lidars;
}

inline Scene must_parse(const std::string& yaml) {
  auto s = parse_scene_text(yaml, "test.yaml");
  if (!s) ADD_FAILURE() << s.error().message;
  return s ? s.value() : Scene{};
}

}  // namespace pitsense::sim::test
