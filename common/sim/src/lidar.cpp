#include "pitsense/sim/lidar.hpp"

#include <algorithm>
#include <cmath>

#include "pitsense/sim/rng.hpp"

namespace pitsense::sim {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
// Detection threshold: 10 % remission at 40 m (LMS511 PRO SR typical range at 10 %).
constexpr double kPowerThreshold = 0.10 / (40.0 * 40.0);
// RSSI saturation: 90 % remission at 2 m.
constexpr double kPowerSaturation = 0.90 / (2.0 * 2.0);
// Rain: two-way extinction coefficient alpha [1/m] (light rain, ~4 dB/km one way) and
// the per-beam probability of a droplet return in 0.7 .. 6 m.
constexpr double kRainAlpha = 0.001;
constexpr double kRainDropProbability = 0.03;
// Night: statistical noise x1.3 (the paper's night runs show slightly larger errors, §5).
constexpr double kNightSigmaScale = 1.3;

struct Ret {
  double r, p;
};

double rssi_of(double p) {
  const double db = 10.0 * std::log10(p / kPowerThreshold);
  const double full = 10.0 * std::log10(kPowerSaturation / kPowerThreshold);
  return std::clamp(std::round(1.0 + 254.0 * db / full), 1.0, 255.0);
}
}  // namespace

const char* to_string(SpuriousKind k) {
  switch (k) {
    case SpuriousKind::kDroplet:
      return "droplet";
  }
  return "?";
}

int beams_for_step(uint32_t step_1e4deg) {
  return static_cast<int>(std::llround(1900000.0 / step_1e4deg)) + 1;
}

uint32_t step_to_1e4deg(double step_deg) {
  static constexpr uint32_t kSteps[] = {1667, 2500, 3333, 5000, 6667, 10000};
  uint32_t best = kSteps[0];
  for (uint32_t s : kSteps) {
    if (std::abs(s * 1e-4 - step_deg) < std::abs(best * 1e-4 - step_deg)) best = s;
  }
  return best;
}

double lms5xx_range_sigma_m(double r) {
  if (r <= 10.0) return 0.007;
  if (r <= 20.0) return 0.009;
  return 0.009 + 0.00015 * (r - 20.0);
}

UtcTime synchronizer_stamp(UtcTime arrival, double resolution_s) {
  const int64_t q = std::max<int64_t>(1, static_cast<int64_t>(std::llround(resolution_s * 1e9)));
  int64_t ns = arrival.ns / q * q;
  if (arrival.ns < 0 && ns != arrival.ns) ns -= q;
  return UtcTime{ns};
}

LidarModel::LidarModel(const Scene& scene, int index, const World& world, const Trajectory& trajectory)
    : scene_(scene), index_(index), cfg_(scene.lidars.at(static_cast<size_t>(index))), world_(world), traj_(trajectory) {
  T_base_lidar_ = Eigen::Isometry3d::Identity();
  T_base_lidar_.linear() = (Eigen::AngleAxisd(cfg_.yaw_deg * kDeg, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(cfg_.pitch_deg * kDeg, Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(cfg_.roll_deg * kDeg, Eigen::Vector3d::UnitX()))
                               .toRotationMatrix();
  T_base_lidar_.translation() = Eigen::Vector3d(cfg_.mount_m[0], cfg_.mount_m[1], cfg_.mount_m[2]);
  step_1e4_ = step_to_1e4deg(cfg_.step_deg);
  n_beams_ = beams_for_step(step_1e4_);

  Rng rng(mix_seed(scene.seed, 0x11DA5, static_cast<uint64_t>(index)));
  // Per-device systematic error a + b r: |a| <= 15 mm, |b| <= 1 mm/m keeps it within the
  // datasheet's +-25 mm (1-10 m) and +-35 mm (10-20 m).
  const double a = rng.uniform(-0.015, 0.015);
  const double b = rng.uniform(-0.001, 0.001);
  const double drift = rng.uniform(-30.0, 30.0);
  const double offset = rng.uniform(60.0, 3600.0);
  const uint32_t counter0 = static_cast<uint32_t>(rng.next() % 60000);
  const uint32_t serial = 18000000u + static_cast<uint32_t>(rng.next() % 999999);
  if (scene.noise) {
    bias_a_ = cfg_.systematic_error_m ? *cfg_.systematic_error_m : a;
    bias_b_ = cfg_.systematic_error_m ? 0.0 : b;
  }
  drift_ppm_ = cfg_.drift_given ? cfg_.clock_drift_ppm : drift;
  clock_offset_s_ = cfg_.clock_offset_s ? *cfg_.clock_offset_s : offset;
  counter0_ = counter0;
  serial_ = cfg_.serial != 0 ? cfg_.serial : serial;
  period_s_ = (1.0 / cfg_.rate_hz) / (1.0 + drift_ppm_ * 1e-6);
  beam_dt_s_ = period_s_ * (step_1e4_ * 1e-4) / 360.0;
  sigma_scale_ = scene.conditions == Conditions::kNight ? kNightSigmaScale : 1.0;
}

UtcTime LidarModel::frame_start(uint64_t n) const {
  return scene_.start_utc + Duration::from_seconds(cfg_.phase_s + static_cast<double>(n) * period_s_);
}

uint64_t LidarModel::frames_before(UtcTime end) const {
  const double span = (end - scene_.start_utc).seconds() - cfg_.phase_s - scene_.sync.latency_s;
  if (span <= 0) return 0;
  return static_cast<uint64_t>(std::floor(span / period_s_));
}

SensorTicks LidarModel::ticks_at(UtcTime t) const {
  const double dev_s = clock_offset_s_ + (t - scene_.start_utc).seconds() * (1.0 + drift_ppm_ * 1e-6);
  return SensorTicks{static_cast<uint32_t>(static_cast<uint64_t>(std::llround(dev_s * 1e6)) & 0xFFFFFFFFull)};
}

LidarFrame LidarModel::scan(uint64_t n) const {
  LidarFrame f;
  f.lidar_index = index_;
  f.serial = serial_;
  f.frame_number = n;
  f.scan_counter = counter0_ + static_cast<uint32_t>(n);
  f.telegram_counter = counter0_ + 391u + static_cast<uint32_t>(n);
  f.scan_rate_hz = cfg_.rate_hz;
  f.step_1e4deg = step_1e4_;
  f.start_1e4deg = -50000;
  f.n_beams = n_beams_;
  f.echoes = cfg_.echoes;
  f.first_beam_utc = frame_start(n);
  f.beam_dt_s = beam_dt_s_;
  for (int e = 0; e < f.echoes; ++e) {
    f.range_m[static_cast<size_t>(e)].assign(static_cast<size_t>(n_beams_), 0.0f);
    f.rssi[static_cast<size_t>(e)].assign(static_cast<size_t>(n_beams_), 0.0f);
  }

  Rng rng(mix_seed(scene_.seed, 0xF0A3E, static_cast<uint64_t>(index_), n));
  const bool noise = scene_.noise;
  const bool rain = scene_.conditions == Conditions::kRain;

  // Arrival at the synchronizer: first beam + latency + uniform jitter (DESIGN §4/§5).
  const double jitter = noise ? rng.uniform(0.0, scene_.sync.jitter_s) : 0.0;
  f.arrival_utc = f.first_beam_utc + Duration::from_seconds(scene_.sync.latency_s + jitter);
  f.sync_stamp_utc = synchronizer_stamp(f.arrival_utc, scene_.sync.resolution_s);
  f.ticks_scan_start = ticks_at(f.first_beam_utc);
  f.ticks_transmit = ticks_at(f.arrival_utc - Duration::from_us(100));

  // Sub-ray pattern in the sensor frame: (in-plane angle offset, out-of-plane offset, weight).
  const double h = 0.7 * 0.5 * cfg_.beam_divergence_mrad * 1e-3;
  static constexpr int kSub = 5;
  const double sub[kSub][3] = {{0, 0, 0.4}, {h, 0, 0.15}, {-h, 0, 0.15}, {0, h, 0.15}, {0, -h, 0.15}};

  Ret rets[kSub * Hits::kMax + 1];
  for (int k = 0; k < n_beams_; ++k) {
    const UtcTime tk = f.first_beam_utc + Duration::from_seconds(k * beam_dt_s_);
    const Eigen::Isometry3d T = traj_.pose_at(tk).transform() * T_base_lidar_;
    const Eigen::Vector3d origin = T.translation();
    const double a = f.angle_deg(k) * kDeg - kPi / 2;
    int nr = 0;
    for (const auto& s : sub) {
      const double aa = a + s[0];
      const Eigen::Vector3d dl(std::cos(aa) * std::cos(s[1]), std::sin(aa) * std::cos(s[1]), std::sin(s[1]));
      const Eigen::Vector3d d = T.linear() * dl;
      Hits hits;
      world_.cast(origin, d, kMaxRangeM, hits);
      double energy = s[2];
      for (int j = 0; j < hits.count; ++j) {
        const Hit& hh = hits.hit[j];
        const double cosi = std::max(0.0, -hh.normal.dot(d));
        const double frac = hh.transmission > 0 ? (1.0 - hh.transmission) : 1.0;
        double p = energy * frac * hh.reflectivity * cosi / (hh.range_m * hh.range_m);
        if (rain) p *= std::exp(-2.0 * kRainAlpha * hh.range_m);
        rets[nr++] = Ret{hh.range_m, p};
        energy *= hh.transmission;
        if (energy <= 0) break;
      }
    }
    std::sort(rets, rets + nr, [](const Ret& x, const Ret& y) { return x.r < y.r; });
    // Cluster into echoes.
    Ret echoes[kSub * Hits::kMax + 1];
    int ne = 0;
    for (int i = 0; i < nr; ++i) {
      if (rets[i].p <= 0) continue;
      if (ne > 0 && rets[i].r - echoes[ne - 1].r / echoes[ne - 1].p < kEchoSeparationM) {
        echoes[ne - 1].r += rets[i].r * rets[i].p;  // accumulate power-weighted range
        echoes[ne - 1].p += rets[i].p;
      } else {
        echoes[ne++] = Ret{rets[i].r * rets[i].p, rets[i].p};
      }
    }
    Ret det[kSub * Hits::kMax + 2];
    int nd = 0;
    int droplet = -1;  // index into det of the droplet return, if any
    if (rain && noise && rng.uniform() < kRainDropProbability) {
      droplet = nd;
      const double r = rng.uniform(kMinRangeM, 6.0);
      det[nd++] = Ret{r, kPowerThreshold * rng.uniform(1.2, 20.0)};
    }
    for (int i = 0; i < ne; ++i) {
      const double r = echoes[i].r / echoes[i].p;
      if (echoes[i].p < kPowerThreshold || r < kMinRangeM || r > kMaxRangeM) continue;
      det[nd++] = Ret{r, echoes[i].p};
    }
    // Channels: first ... last; when more echoes than channels keep the first ones and the last.
    const int ch = f.echoes;
    int take[kMaxEchoes];
    int nt = 0;
    if (nd <= ch) {
      for (int i = 0; i < nd; ++i) take[nt++] = i;
    } else {
      for (int i = 0; i < ch - 1; ++i) take[nt++] = i;
      take[nt++] = nd - 1;
    }
    for (int e = 0; e < nt; ++e) {
      double r = det[take[e]].r;
      if (noise) {
        const double sigma = cfg_.range_sigma_m ? *cfg_.range_sigma_m : lms5xx_range_sigma_m(r) * sigma_scale_;
        r += bias_m(r) + sigma * rng.normal();
      }
      f.range_m[static_cast<size_t>(e)][static_cast<size_t>(k)] = static_cast<float>(r);
      f.rssi[static_cast<size_t>(e)][static_cast<size_t>(k)] = static_cast<float>(rssi_of(det[take[e]].p));
      if (take[e] == droplet) {
        SpuriousReturn sr;
        sr.beam = k;
        sr.echo = e;
        sr.kind = SpuriousKind::kDroplet;
        sr.range_m = static_cast<float>(r);
        sr.beam_utc = tk;
        const Eigen::Vector3d dir = T.linear() * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
        sr.site_xyz_m = origin + static_cast<double>(sr.range_m) * dir;
        f.spurious.push_back(sr);
      }
    }
  }
  return f;
}

}  // namespace pitsense::sim
