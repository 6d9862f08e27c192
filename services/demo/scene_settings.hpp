// OVERVIEW
// The scene -> service settings of `pitsense demo`: every setting of timesync, pose and the
// assembler that depends on the site and the machine is taken from the scene, so any valid
// scene runs with the shipped service configs as templates.
//
//   timesync   lidars[i]: id, index i (the simulator's sync-frame index), transmission latency
//              = sync.latency_s + sync.jitter_s / 2 (the mean of the synchronizer model);
//              gnss_time.leap_seconds, gnss_time.reference_year from the scene's start time
//   pose       site.origin and site.geoid_separation_fallback_m from the scene's site;
//              vehicle.antenna_lever_m = gnss.lever_arm_m; time.leap_seconds / reference_year;
//   assembler  lidars[i]: id, xyz_m = mount_m, rpy_deg = [roll, pitch, yaw] (both use
//              R = Rz(yaw) Ry(pitch) Rx(roll)); sweep.max_duration_s no shorter than 1.5
//              limit-to-limit swings (a slow, wide swing is one sweep, not several)
// Keys of a template LiDAR entry that the scene does not set (range gates, clock tolerances)
// are copied from the template's first entry, so their defaults stay stated once, in
// deploy/config. A scene that cannot be mapped is refused with "file:key: reason" lines
// before any process starts.
//
// Pure: YAML nodes in memory, no file I/O (demo.cpp reads and writes the files).
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>

#include "pitsense/core/result.hpp"
#include "pitsense/sim/scene.hpp"

namespace pitsense::demo {

/// The service config templates (parsed YAML, modified in place) and their file names for
/// error messages.
struct ServiceTemplates {
  YAML::Node timesync, pose, assembler;
  std::string timesync_file, pose_file, assembler_file;
};

/// Checks that the scene maps onto the services (LiDAR ids usable as topic names and unique,
/// at most 255 LiDARs, templates with a LiDAR entry), then writes the scene's settings into
/// the templates. Errors: code "scene", one "file:key: reason" per line.
[[nodiscard]] Status apply_scene(const sim::Scene& scene, ServiceTemplates& t);

/// True when `id` can be one token of a ROS 2 topic name: [A-Za-z][A-Za-z0-9_]*, no "__".
bool valid_topic_token(const std::string& id);

}  // namespace pitsense::demo
