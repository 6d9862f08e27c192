// Scene reading and validation (DESIGN §6). Every default lives in scene.hpp (the struct
// initialisers) and is documented in common/sim/README.md; this file only reads and checks.
#include "pitsense/sim/scene.hpp"

#include <cmath>
#include <charconv>
#include <set>
#include <sstream>

namespace pitsense::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kMaxRangeM = 80.0;

double wrap180(double deg) {
  double d = std::fmod(deg + 180.0, 360.0);
  if (d < 0) d += 360.0;
  return d - 180.0;
}

template <size_t N>
std::array<double, N> to_array(const std::vector<double>& v) {
  std::array<double, N> a{};
  for (size_t i = 0; i < N && i < v.size(); ++i) a[i] = v[i];
  return a;
}

void read_object(config::Node& n, ObjectConfig& o) {
  o.name = n.get<std::string>("name");
  const std::string shape = n.get_enum("shape", {"box", "cylinder", "cone", "tree", "fence"});
  o.center_m = to_array<2>(n.get_vector("center_m", 2, {-10000, 10000}));
  if (auto r = n.get_optional<double>("reflectivity", {0.01, 1.0})) o.reflectivity = *r;
  const config::Range pos{1e-3, 1000};
  if (shape == "box") {
    o.shape = Shape::kBox;
    o.yaw_deg = n.get_optional<double>("yaw_deg", {-360, 360}).value_or(0.0);
    auto size = n.get_vector_optional("size_m", 0, pos);
    auto h = n.get_optional<double>("height_m", pos);
    if (!size) {
      if (!n.has("size_m")) n.error("size_m", "missing required key");
    } else if (size->size() == 3) {
      o.size_m = {(*size)[0], (*size)[1], (*size)[2]};
      if (h && std::abs(*h - (*size)[2]) > 1e-9) {
        std::ostringstream os;
        os << "height_m " << *h << " disagrees with size_m[2] " << (*size)[2];
        n.error("height_m", os.str());
      }
    } else if (size->size() == 2) {
      if (!h) {
        n.error("size_m", "has 2 values [length, width]; then height_m is required");
      } else {
        o.size_m = {(*size)[0], (*size)[1], *h};
      }
    } else {
      n.error("size_m", "expected [length, width, height] or [length, width]");
    }
    o.height_m = o.size_m[2];
  } else if (shape == "cylinder" || shape == "cone") {
    o.shape = shape == "cylinder" ? Shape::kCylinder : Shape::kCone;
    o.radius_m = n.get<double>("radius_m", pos);
    o.height_m = n.get<double>("height_m", pos);
  } else if (shape == "tree") {
    o.shape = Shape::kTree;
    o.trunk_radius_m = n.get<double>("trunk_radius_m", pos);
    o.crown_radius_m = n.get<double>("crown_radius_m", pos);
    o.height_m = n.get<double>("height_m", pos);
    if (o.crown_radius_m > 0 && o.height_m > 0 && 2 * o.crown_radius_m >= o.height_m) {
      n.error("crown_radius_m", "crown diameter must be below height_m (the trunk needs room)");
    }
    if (o.trunk_radius_m >= o.crown_radius_m && o.crown_radius_m > 0) {
      n.error("trunk_radius_m", "must be smaller than crown_radius_m");
    }
  } else if (shape == "fence") {
    o.shape = Shape::kFence;
    o.yaw_deg = n.get_optional<double>("yaw_deg", {-360, 360}).value_or(0.0);
    o.length_m = n.get<double>("length_m", pos);
    o.height_m = n.get<double>("height_m", pos);
    if (auto s = n.get_optional<double>("post_spacing_m", {0.2, 100})) o.post_spacing_m = *s;
    if (auto c = n.get_optional<int>("rail_count", {1, 10})) o.rail_count = *c;
  }
  n.finish();
}

// Smallest angular half-width [deg] an object subtends from the swing axis (for coverage).
double half_width_deg(const ObjectConfig& o, double dist) {
  double r = 0;
  switch (o.shape) {
    case Shape::kBox: r = 0.5 * std::hypot(o.size_m[0], o.size_m[1]); break;
    case Shape::kCylinder:
    case Shape::kCone: r = o.radius_m; break;
    case Shape::kTree: r = o.crown_radius_m; break;
    case Shape::kFence: r = 0.5 * o.length_m; break;
  }
  if (dist <= r) return 180.0;
  return std::asin(r / dist) * 180.0 / kPi;
}

}  // namespace

const char* to_string(Shape s) {
  switch (s) {
    case Shape::kBox: return "box";
    case Shape::kCylinder: return "cylinder";
    case Shape::kCone: return "cone";
    case Shape::kTree: return "tree";
    case Shape::kFence: return "fence";
  }
  return "?";
}

const char* to_string(Conditions c) {
  switch (c) {
    case Conditions::kDay: return "day";
    case Conditions::kNight: return "night";
    case Conditions::kRain: return "rain";
  }
  return "?";
}

bool lms5xx_allows(double step_deg, double rate_hz) {
  // LMS5xx PRO/Heavy Duty operating instructions (8013796, "Direction measurement" and
  // LMPscancfg): rates 25/35/50/75/100 Hz, steps 0.1667/0.25/0.3333/0.5/0.6667/1 deg; the
  // finest step at a rate is 0.1667 @ 25, 0.25 @ 35, 0.3333 @ 50, 0.5 @ 75, 0.6667 @ 100 Hz.
  struct Pair { double rate, finest; };
  static constexpr Pair kPairs[] = {{25, 0.1667}, {35, 0.25}, {50, 0.3333}, {75, 0.5}, {100, 0.6667}};
  static constexpr double kSteps[] = {0.1667, 0.25, 0.3333, 0.5, 0.6667, 1.0};
  bool step_ok = false;
  for (double s : kSteps) step_ok = step_ok || std::abs(step_deg - s) < 6e-4;
  if (!step_ok) return false;
  for (const auto& p : kPairs) {
    if (std::abs(rate_hz - p.rate) < 1e-9) return step_deg > p.finest - 6e-4;
  }
  return false;
}

std::optional<UtcTime> parse_iso8601_utc(const std::string& text) {
  // YYYY-MM-DDTHH:MM:SS[.fraction]Z
  if (text.size() < 20 || text.back() != 'Z') return std::nullopt;
  auto num = [&](size_t pos, size_t len, int& out) {
    if (pos + len > text.size()) return false;
    auto r = std::from_chars(text.data() + pos, text.data() + pos + len, out);
    return r.ec == std::errc() && r.ptr == text.data() + pos + len;
  };
  int y = 0, mo = 0, d = 0, h = 0, mi = 0, si = 0;
  if (!num(0, 4, y) || text[4] != '-' || !num(5, 2, mo) || text[7] != '-' || !num(8, 2, d) ||
      text[10] != 'T' || !num(11, 2, h) || text[13] != ':' || !num(14, 2, mi) || text[16] != ':' ||
      !num(17, 2, si)) {
    return std::nullopt;
  }
  double frac = 0;
  if (text.size() > 20) {
    if (text[19] != '.') return std::nullopt;
    double scale = 0.1;
    for (size_t i = 20; i + 1 < text.size(); ++i) {
      if (text[i] < '0' || text[i] > '9') return std::nullopt;
      frac += (text[i] - '0') * scale;
      scale *= 0.1;
    }
  }
  if (y < 1980 || y > 2100 || mo < 1 || mo > 12 || d < 1 || d > 31 || h > 23 || mi > 59 || si > 59) {
    return std::nullopt;
  }
  return utc_from_civil(y, static_cast<unsigned>(mo), static_cast<unsigned>(d),
                        static_cast<unsigned>(h), static_cast<unsigned>(mi), si + frac);
}

Result<Scene> parse_scene_text(const std::string& yaml, const std::string& name) {
  auto doc = config::load_string(yaml, name);
  if (!doc) return doc.error();
  return parse_scene(doc.value());
}

Result<Scene> load_scene(const std::string& path) {
  auto doc = config::load_file(path);
  if (!doc) return doc.error();
  return parse_scene(doc.value());
}

Result<Scene> parse_scene(const config::Document& doc) {
  config::Reader reader(doc);
  config::Node root = reader.root();
  Scene sc;
  sc.file = doc.file;

  if (auto v = root.get_optional<uint64_t>("seed")) sc.seed = *v;
  if (auto v = root.get_optional<double>("duration_s", {0.01, 86400})) sc.duration_s = *v;
  if (auto v = root.get_optional<std::string>("start_utc")) {
    if (auto t = parse_iso8601_utc(*v)) {
      sc.start_utc = *t;
    } else {
      root.error("start_utc", "expected YYYY-MM-DDTHH:MM:SS[.f]Z (UTC, 1980..2100), got '" + *v + "'");
    }
  }
  if (auto v = root.get_optional<int>("leap_seconds", {0, 100})) sc.leap_seconds = *v;
  if (auto v = root.get_optional<bool>("noise")) sc.noise = *v;
  if (auto c = root.get_enum_optional("conditions", {"day", "night", "rain"})) {
    sc.conditions = *c == "night" ? Conditions::kNight : *c == "rain" ? Conditions::kRain : Conditions::kDay;
  }

  // site
  {
    auto site = root.child("site");
    auto origin = site.child("origin");
    sc.site.origin.lat_deg = origin.get<double>("lat_deg", {-90, 90});
    sc.site.origin.lon_deg = origin.get<double>("lon_deg", {-180, 180});
    sc.site.origin.alt_m = origin.get<double>("alt_m", {-1000, 10000});
    origin.finish();
    if (auto v = site.get_optional<double>("ground_z_m", {-1000, 1000})) sc.site.ground_z_m = *v;
    if (auto v = site.get_optional<double>("ground_reflectivity", {0.01, 1})) sc.site.ground_reflectivity = *v;
    if (auto v = site.get_optional<double>("geoid_separation_m", {-150, 150})) sc.site.geoid_separation_m = *v;
    site.finish();
  }

  // objects
  {
    std::set<std::string> names;
    auto objs = root.children("objects");
    for (auto& n : objs) {
      ObjectConfig o;
      read_object(n, o);
      if (!o.name.empty() && !names.insert(o.name).second) n.error("name", "duplicate object name '" + o.name + "'");
      sc.objects.push_back(o);
    }
  }

  // platform
  {
    auto p = root.child("platform");
    sc.platform.position_m = to_array<2>(p.get_vector("position_m", 2, {-10000, 10000}));
    if (auto v = p.get_vector_optional("rail_velocity_m_s", 2, {-5, 5})) sc.platform.rail_velocity_m_s = to_array<2>(*v);
    auto s = p.child("swing");
    auto& sw = sc.platform.swing;
    sw.from_deg = s.get<double>("from_deg", {-720, 720});
    sw.to_deg = s.get<double>("to_deg", {-720, 720});
    sw.rate_deg_s = s.get<double>("rate_deg_s", {0.1, 180});
    if (auto v = s.get_optional<double>("accel_deg_s2", {0.1, 10000})) sw.accel_deg_s2 = *v;
    if (auto v = s.get_optional<double>("dwell_s", {0, 3600})) sw.dwell_s = *v;
    if (auto v = s.get_optional<double>("start_delay_s", {0, 3600})) sw.start_delay_s = *v;
    if (sw.to_deg <= sw.from_deg) s.error("to_deg", "must be greater than from_deg");
    s.finish();
    if (auto vib = p.child_optional("vibration")) {
      auto& vc = sc.platform.vibration;
      if (auto v = vib->get_optional<double>("amplitude_deg", {0, 2})) vc.amplitude_deg = *v;
      if (auto v = vib->get_optional<double>("frequency_hz", {0.01, 100})) vc.frequency_hz = *v;
      if (auto v = vib->get_optional<double>("amplitude_z_m", {0, 0.1})) vc.amplitude_z_m = *v;
      vib->finish();
    }
    p.finish();
  }

  // lidars
  {
    std::set<std::string> ids;
    auto ls = root.children("lidars");
    if (ls.empty() && root.has("lidars")) root.error("lidars", "needs at least one LiDAR");
    if (ls.size() > 8) root.error("lidars", "at most 8 LiDARs");
    for (auto& n : ls) {
      LidarConfig l;
      l.id = n.get<std::string>("id");
      l.yaw_deg = n.get<double>("yaw_deg", {-180, 180});
      l.step_deg = n.get<double>("step_deg", {0.1, 1.0});
      l.rate_hz = n.get<double>("rate_hz", {25, 100});
      if (auto v = n.get_optional<double>("roll_deg", {-180, 180})) l.roll_deg = *v;
      if (auto v = n.get_optional<double>("pitch_deg", {-90, 90})) l.pitch_deg = *v;
      if (auto v = n.get_vector_optional("mount_m", 3, {-50, 50})) l.mount_m = to_array<3>(*v);
      if (auto v = n.get_optional<int>("echoes", {1, 5})) l.echoes = *v;
      if (auto v = n.get_optional<double>("beam_divergence_mrad", {0, 50})) l.beam_divergence_mrad = *v;
      l.systematic_error_m = n.get_optional<double>("systematic_error_m", {-0.5, 0.5});
      l.range_sigma_m = n.get_optional<double>("range_sigma_m", {0, 1});
      if (auto v = n.get_optional<double>("clock_drift_ppm", {-500, 500})) {
        l.clock_drift_ppm = *v;
        l.drift_given = true;
      }
      l.clock_offset_s = n.get_optional<double>("clock_offset_s", {0, 4000});
      if (auto v = n.get_optional<double>("phase_s", {0, 1})) l.phase_s = *v;
      if (auto v = n.get_optional<uint32_t>("serial")) l.serial = *v;
      if (l.step_deg > 0 && l.rate_hz > 0 && !lms5xx_allows(l.step_deg, l.rate_hz)) {
        std::ostringstream os;
        os << "step " << l.step_deg << " deg at " << l.rate_hz
           << " Hz is not an LMS5xx setting (rates 25/35/50/75/100 Hz; finest step 0.1667 @ 25, "
              "0.25 @ 35, 0.3333 @ 50, 0.5 @ 75, 0.6667 @ 100 Hz; steps 0.1667/0.25/0.3333/0.5/0.6667/1)";
        n.error("step_deg", os.str());
      }
      if (!l.id.empty() && !ids.insert(l.id).second) n.error("id", "duplicate LiDAR id '" + l.id + "'");
      n.finish();
      sc.lidars.push_back(l);
    }
  }

  // gnss (optional block; every key optional)
  if (auto g = root.child_optional("gnss")) {
    auto& gc = sc.gnss;
    if (auto v = g->get_optional<double>("rate_hz", {1, 100})) {
      gc.rate_hz = *v;
      const double period_ms = 1000.0 / *v;
      if (std::abs(period_ms - std::round(period_ms)) > 1e-9) g->error("rate_hz", "1000 / rate_hz must be a whole number of ms");
    }
    if (auto v = g->get_optional<double>("horizontal_sigma_m", {0, 100})) gc.horizontal_sigma_m = *v;
    if (auto v = g->get_optional<double>("vertical_sigma_m", {0, 100})) gc.vertical_sigma_m = *v;
    if (auto v = g->get_optional<double>("ppm", {0, 100})) gc.ppm = *v;
    if (auto v = g->get_optional<double>("heading_sigma_deg", {0, 10})) gc.heading_sigma_deg = *v;
    if (auto v = g->get_optional<double>("roll_pitch_sigma_deg", {0, 10})) gc.roll_pitch_sigma_deg = *v;
    if (auto v = g->get_optional<double>("baseline_m", {0.2, 20})) gc.baseline_m = *v;
    if (auto v = g->get_optional<double>("correlation_s", {0, 3600})) gc.correlation_s = *v;
    if (auto v = g->get_optional<double>("latency_s", {0, 1})) gc.latency_s = *v;
    if (auto v = g->get_vector_optional("lever_arm_m", 3, {-50, 50})) gc.lever_arm_m = to_array<3>(*v);
    if (auto v = g->get_optional<int>("satellites", {0, 99})) gc.satellites = *v;
    if (auto v = g->get_optional<double>("hdop", {0.1, 99})) gc.hdop = *v;
    if (auto v = g->get_optional<bool>("gpfpd")) gc.gpfpd = *v;
    if (auto o = g->child_optional("outage")) {
      OutageConfig oc;
      oc.start_s = o->get<double>("start_s", {0, 86400});
      oc.duration_s = o->get<double>("duration_s", {0, 86400});
      if (auto v = o->get_optional<double>("refix_s", {0, 3600})) oc.refix_s = *v;
      o->finish();
      gc.outage = oc;
    }
    g->finish();
  }

  if (auto s = root.child_optional("sync")) {
    if (auto v = s->get_optional<double>("latency_s", {0, 1})) sc.sync.latency_s = *v;
    if (auto v = s->get_optional<double>("jitter_s", {0, 0.1})) sc.sync.jitter_s = *v;
    if (auto v = s->get_optional<double>("resolution_s", {1e-9, 0.01})) sc.sync.resolution_s = *v;
    s->finish();
  }
  root.finish();

  // Cross checks: every object within range and inside some LiDAR's swept azimuths.
  const auto& sw = sc.platform.swing;
  if (reader.ok() && !sc.lidars.empty()) {
    for (size_t i = 0; i < sc.objects.size(); ++i) {
      const auto& o = sc.objects[i];
      const std::string key = "objects[" + std::to_string(i) + "].center_m";
      const double dx = o.center_m[0] - sc.platform.position_m[0];
      const double dy = o.center_m[1] - sc.platform.position_m[1];
      const double dist = std::hypot(dx, dy);
      if (dist > kMaxRangeM - 1.0) {
        std::ostringstream os;
        os << "object '" << o.name << "' is " << dist << " m from the swing axis, beyond the LiDAR range (80 m)";
        reader.add_error(key, os.str());
        continue;
      }
      if (dist < 1.0) {
        reader.add_error(key, "object '" + o.name + "' stands on the swing axis");
        continue;
      }
      const double az = std::atan2(dy, dx) * 180.0 / kPi;
      const double hw = half_width_deg(o, dist);
      bool covered = false;
      for (const auto& l : sc.lidars) {
        // Swept azimuths of this LiDAR: [from + yaw, to + yaw]; centre and half width.
        const double mid = 0.5 * (sw.from_deg + sw.to_deg) + l.yaw_deg;
        const double half = 0.5 * (sw.to_deg - sw.from_deg);
        if (half >= 180.0 || std::abs(wrap180(az - mid)) <= half + hw) covered = true;
      }
      if (!covered) {
        std::ostringstream os;
        os.precision(4);
        os << "object '" << o.name << "' at azimuth " << az << " deg is outside every LiDAR's swept"
           << " range (swing limits +- LiDAR yaw)";
        reader.add_error(key, os.str());
      }
    }
  }
  if (reader.ok() && sc.gnss.outage && sc.gnss.outage->start_s > sc.duration_s) {
    reader.add_error("gnss.outage.start_s", "starts after duration_s");
  }

  if (!reader.ok()) return reader.as_error();
  return sc;
}

}  // namespace pitsense::sim
