#include "pitsense/sim/truth.hpp"

#include <nlohmann/json.hpp>

#include <cinttypes>
#include <cmath>
#include <sstream>

namespace pitsense::sim::truth {
namespace {

std::string fmt(double v, int prec) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(prec);
  os << v;
  return os.str();
}

nlohmann::json object_json(const Scene& sc, const ObjectConfig& o) {
  nlohmann::json j;
  j["name"] = o.name;
  j["shape"] = to_string(o.shape);
  j["center_m"] = {o.center_m[0], o.center_m[1]};
  j["height_m"] = o.height_m;
  j["top_z_m"] = sc.site.ground_z_m + o.height_m;
  j["reflectivity"] = o.reflectivity;
  switch (o.shape) {
    case Shape::kBox:
      j["size_m"] = {o.size_m[0], o.size_m[1], o.size_m[2]};
      j["yaw_deg"] = o.yaw_deg;
      break;
    case Shape::kCylinder:
    case Shape::kCone: j["radius_m"] = o.radius_m; break;
    case Shape::kTree:
      j["trunk_radius_m"] = o.trunk_radius_m;
      j["crown_radius_m"] = o.crown_radius_m;
      break;
    case Shape::kFence:
      j["length_m"] = o.length_m;
      j["yaw_deg"] = o.yaw_deg;
      j["post_spacing_m"] = o.post_spacing_m;
      j["rail_count"] = o.rail_count;
      break;
  }
  return j;
}

}  // namespace

std::string trajectory_header() {
  return "t_utc_ns,x_m,y_m,z_m,yaw_rad,pitch_rad,roll_rad,roll_rate_rad_s,pitch_rate_rad_s,yaw_rate_rad_s\n";
}

std::string trajectory_row(const TruePose& p) {
  std::string s = std::to_string(p.t.ns);
  s += "," + fmt(p.position_m.x(), 6) + "," + fmt(p.position_m.y(), 6) + "," + fmt(p.position_m.z(), 6);
  s += "," + fmt(p.yaw_rad, 9) + "," + fmt(p.pitch_rad, 9) + "," + fmt(p.roll_rad, 9);
  s += "," + fmt(p.rates_rad_s.x(), 9) + "," + fmt(p.rates_rad_s.y(), 9) + "," + fmt(p.rates_rad_s.z(), 9);
  return s + "\n";
}

std::string frames_header() {
  return "lidar_id,lidar_index,frame,scan_counter,telegram_counter,first_beam_utc_ns,beam_dt_ns,"
         "arrival_utc_ns,sync_stamp_utc_ns,configured_latency_ns,ticks_scan_start_us,ticks_transmit_us,n_beams\n";
}

std::string frames_row(const Scene& scene, const LidarFrame& f) {
  std::string s = scene.lidars.at(static_cast<size_t>(f.lidar_index)).id;
  s += "," + std::to_string(f.lidar_index) + "," + std::to_string(f.frame_number) + "," +
       std::to_string(f.scan_counter & 0xFFFFu) + "," + std::to_string(f.telegram_counter & 0xFFFFu);
  s += "," + std::to_string(f.first_beam_utc.ns) + "," + fmt(f.beam_dt_s * 1e9, 3);
  s += "," + std::to_string(f.arrival_utc.ns) + "," + std::to_string(f.sync_stamp_utc.ns);
  s += "," + std::to_string(Duration::from_seconds(scene.sync.latency_s).ns);
  s += "," + std::to_string(f.ticks_scan_start.us) + "," + std::to_string(f.ticks_transmit.us);
  s += "," + std::to_string(f.n_beams);
  return s + "\n";
}

std::string spurious_header() {
  return "lidar_id,lidar_index,frame,sync_stamp_utc_ns,beam,echo,beam_utc_ns,range_m,kind,x_m,y_m,"
         "z_m\n";
}

std::string spurious_rows(const Scene& scene, const LidarFrame& f) {
  if (f.spurious.empty()) return {};
  const std::string head = scene.lidars.at(static_cast<size_t>(f.lidar_index)).id + "," +
                           std::to_string(f.lidar_index) + "," + std::to_string(f.frame_number) +
                           "," + std::to_string(f.sync_stamp_utc.ns) + ",";
  std::string s;
  s.reserve(f.spurious.size() * (head.size() + 80));
  for (const auto& r : f.spurious) {
    s += head + std::to_string(r.beam) + "," + std::to_string(r.echo) + "," +
         std::to_string(r.beam_utc.ns) + "," + fmt(r.range_m, 4) + "," + to_string(r.kind) + "," +
         fmt(r.site_xyz_m.x(), 4) + "," + fmt(r.site_xyz_m.y(), 4) + "," +
         fmt(r.site_xyz_m.z(), 4) + "\n";
  }
  return s;
}

std::string gnss_header() {
  return "epoch,epoch_utc_ns,output_utc_ns,fix,true_e_m,true_n_m,true_u_m,meas_e_m,meas_n_m,meas_u_m,"
         "true_heading_deg,meas_heading_deg,roll_deg,pitch_deg,lat_deg,lon_deg,alt_msl_m\n";
}

std::string gnss_row(const GnssSample& g) {
  std::string s = std::to_string(g.epoch) + "," + std::to_string(g.epoch_utc.ns) + "," +
                  std::to_string(g.output_utc.ns) + "," + std::to_string(static_cast<int>(g.fix));
  for (int i = 0; i < 3; ++i) s += "," + fmt(g.true_antenna_enu[i], 6);
  for (int i = 0; i < 3; ++i) s += "," + fmt(g.measured_antenna_enu[i], 6);
  s += "," + fmt(g.true_heading_deg, 6) + "," + fmt(g.heading_deg, 6) + "," + fmt(g.roll_deg, 6) + "," +
       fmt(g.pitch_deg, 6) + "," + fmt(g.lat_deg, 10) + "," + fmt(g.lon_deg, 10) + "," + fmt(g.alt_msl_m, 4);
  return s + "\n";
}

std::string objects_json(const Scene& scene) {
  nlohmann::json arr = nlohmann::json::array();
  for (const auto& o : scene.objects) arr.push_back(object_json(scene, o));
  return arr.dump(2) + "\n";
}

std::string effective_config_json(const Simulator& sim) {
  const Scene& sc = sim.scene();
  nlohmann::json j;
  j["file"] = sc.file;
  j["seed"] = sc.seed;
  j["duration_s"] = sc.duration_s;
  j["start_utc"] = sc.start_utc.iso8601();
  j["start_utc_ns"] = sc.start_utc.ns;
  j["leap_seconds"] = sc.leap_seconds;
  j["noise"] = sc.noise;
  j["conditions"] = to_string(sc.conditions);
  j["site"] = {{"origin", {{"lat_deg", sc.site.origin.lat_deg}, {"lon_deg", sc.site.origin.lon_deg}, {"alt_m", sc.site.origin.alt_m}}},
               {"ground_z_m", sc.site.ground_z_m},
               {"ground_reflectivity", sc.site.ground_reflectivity},
               {"geoid_separation_m", sc.site.geoid_separation_m}};
  j["objects"] = nlohmann::json::parse(objects_json(sc));
  const auto& p = sc.platform;
  j["platform"] = {{"position_m", {p.position_m[0], p.position_m[1]}},
                   {"rail_velocity_m_s", {p.rail_velocity_m_s[0], p.rail_velocity_m_s[1]}},
                   {"swing", {{"from_deg", p.swing.from_deg}, {"to_deg", p.swing.to_deg}, {"rate_deg_s", p.swing.rate_deg_s},
                              {"accel_deg_s2", p.swing.accel_deg_s2}, {"dwell_s", p.swing.dwell_s},
                              {"start_delay_s", p.swing.start_delay_s}, {"move_s", sim.trajectory().move_s()},
                              {"cycle_s", sim.trajectory().cycle_s()}}},
                   {"vibration", {{"amplitude_deg", p.vibration.amplitude_deg}, {"frequency_hz", p.vibration.frequency_hz},
                                  {"amplitude_z_m", p.vibration.amplitude_z_m}}}};
  nlohmann::json ls = nlohmann::json::array();
  for (size_t i = 0; i < sc.lidars.size(); ++i) {
    const auto& l = sc.lidars[i];
    const auto& m = sim.lidar(i);
    nlohmann::json lj;
    lj["id"] = l.id;
    lj["index"] = i;
    lj["frame_id"] = "lidar_" + l.id;
    lj["extrinsic"] = {{"parent", "base_link"},
                       {"xyz_m", {l.mount_m[0], l.mount_m[1], l.mount_m[2]}},
                       {"rpy_deg", {l.roll_deg, l.pitch_deg, l.yaw_deg}},
                       {"rotation", "Rz(yaw) Ry(pitch) Rx(roll)"}};
    lj["step_deg"] = l.step_deg;
    lj["step_1e4deg"] = step_to_1e4deg(l.step_deg);
    lj["rate_hz"] = l.rate_hz;
    lj["n_beams"] = m.n_beams();
    lj["start_angle_deg"] = -5.0;
    lj["echoes"] = l.echoes;
    lj["beam_divergence_mrad"] = l.beam_divergence_mrad;
    lj["true_period_s"] = m.period_s();
    lj["true_beam_dt_s"] = m.beam_dt_s();
    lj["systematic_error"] = {{"a_m", m.bias_a_m()}, {"b_m_per_m", m.bias_b()}};
    if (l.range_sigma_m) lj["range_sigma_m"] = *l.range_sigma_m;
    else lj["range_sigma_m"] = "datasheet";
    lj["clock_drift_ppm"] = m.clock_drift_ppm();
    lj["clock_offset_s"] = m.clock_offset_s();
    lj["serial"] = m.serial();
    lj["phase_s"] = l.phase_s;
    ls.push_back(lj);
  }
  j["lidars"] = ls;
  const auto& g = sc.gnss;
  j["gnss"] = {{"rate_hz", g.rate_hz}, {"horizontal_sigma_m", g.horizontal_sigma_m}, {"vertical_sigma_m", g.vertical_sigma_m},
               {"ppm", g.ppm}, {"heading_sigma_deg", g.heading_sigma_deg}, {"roll_pitch_sigma_deg", g.roll_pitch_sigma_deg},
               {"baseline_m", g.baseline_m}, {"correlation_s", g.correlation_s}, {"latency_s", g.latency_s},
               {"lever_arm_m", {g.lever_arm_m[0], g.lever_arm_m[1], g.lever_arm_m[2]}}, {"satellites", g.satellites},
               {"hdop", g.hdop}, {"gpfpd", g.gpfpd}};
  if (g.outage) j["gnss"]["outage"] = {{"start_s", g.outage->start_s}, {"duration_s", g.outage->duration_s}, {"refix_s", g.outage->refix_s}};
  j["sync"] = {{"latency_s", sc.sync.latency_s}, {"jitter_s", sc.sync.jitter_s}, {"resolution_s", sc.sync.resolution_s}};
  return j.dump(2) + "\n";
}

}  // namespace pitsense::sim::truth
