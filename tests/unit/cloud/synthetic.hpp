// Synthetic clouds with ground truth for the cloud tests and benchmarks.
//  - grid_surface(): an organized height field on a regular (frame = x index, beam = y index)
//    grid, spacing s, with Gaussian noise on z; truth = noiseless z.
//  - sweep(): an organized sweep like the shovel's: rotating vertical scan lines (frames) of
//    beams from a sensor 2 m above flat ground with boxes, ray-cast, range noise, optional
//    spurious returns (outliers). Truth: noiseless hit point and surface normal per point.
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <random>
#include <vector>

#include "pitsense/cloud/cloud.hpp"

namespace pitsense::cloud::testing {

struct Truth {
  std::vector<Eigen::Vector3f> point;   // noiseless position
  std::vector<Eigen::Vector3f> normal;  // surface normal there
  std::vector<bool> outlier;            // planted spurious return
};

/// z = height(x, y); nx * ny points at spacing s; x = (i - nx/2 + 0.5) s, y likewise.
inline Cloud grid_surface(int nx, int ny, double s, double sigma,
                          const std::function<double(double, double)>& height, uint32_t seed,
                          Truth* truth = nullptr) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  Cloud c;
  c.organized = true;
  c.reserve(static_cast<size_t>(nx) * ny);
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < ny; ++j) {
      const double x = (i - nx / 2 + 0.5) * s, y = (j - ny / 2 + 0.5) * s;
      const double z = height(x, y);
      c.push_back(Eigen::Vector3f(float(x), float(y), float(z + noise(rng))), 100.f, 0, 0,
                  static_cast<uint32_t>(i), static_cast<uint16_t>(j), 0.f);
      if (truth) {
        truth->point.emplace_back(float(x), float(y), float(z));
        truth->normal.emplace_back(0.f, 0.f, 1.f);
        truth->outlier.push_back(false);
      }
    }
  }
  return c;
}

struct SweepParams {
  size_t target_points = 100000;
  int lidars = 2;
  int beams = 571;                 // 190° fan at 0.3333°
  double range_max_m = 100;        // 200 m x 200 m footprint
  double range_sigma_m = 0.01;
  double outlier_fraction = 0.0;   // spurious returns (uniform range along the ray)
  double frame_step_deg = 0.0;     // swing per frame; 0: frames spread over a full turn
  uint32_t seed = 1;
};

struct Box {
  Eigen::Vector3d lo, hi;
};

/// Ground z = 0, sensor at (0, 0, 2); boxes around the shovel, one 40 m tall wall.
inline Cloud sweep(const SweepParams& p, Truth* truth = nullptr) {
  const std::vector<Box> boxes = {
      {{8, -1, 0}, {10, 1, 2.2}},      {{-12, 4, 0}, {-9, 8, 3.5}},
      {{3, 9, 0}, {5, 12, 1.5}},       {{-6, -14, 0}, {-2, -10, 5}},
      {{60, -30, 0}, {64, 30, 40}},    {{20, 20, 0}, {24, 26, 8}},
  };
  const Eigen::Vector3d s(0, 0, 2);
  // Points per frame: about the downward half of the fan hits the ground (plus boxes).
  const double per_frame = p.beams * 0.52;
  const int frames = std::max(1, static_cast<int>(std::ceil(p.target_points / per_frame)));
  const int frames_per_lidar = (frames + p.lidars - 1) / p.lidars;
  std::mt19937 rng(p.seed);
  std::normal_distribution<double> noise(0.0, p.range_sigma_m);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  Cloud c;
  c.organized = true;
  c.reserve(p.target_points + p.target_points / 10);
  const double kPi = 3.14159265358979323846;
  const double step = 190.0 / (p.beams - 1) * kPi / 180.0;
  for (int l = 0; l < p.lidars; ++l) {
    for (int f = 0; f < frames_per_lidar; ++f) {
      if (c.size() >= p.target_points) break;
      const double az = (l * 90.0) * kPi / 180.0 +
                        (p.frame_step_deg > 0 ? p.frame_step_deg * kPi / 180.0 * f
                                              : 2 * kPi * f / frames_per_lidar);
      const double ca = std::cos(az), sa = std::sin(az);
      for (int b = 0; b < p.beams; ++b) {
        const double el = -95.0 * kPi / 180.0 + b * step;
        // Beyond ±90° the ray points backwards (the fan goes over the top).
        const Eigen::Vector3d d(std::cos(el) * ca, std::cos(el) * sa, std::sin(el));
        double t = p.range_max_m;
        Eigen::Vector3d n(0, 0, 1);
        bool hit = false;
        if (d.z() < -1e-9) {
          const double tg = -s.z() / d.z();
          if (tg < t) { t = tg; hit = true; }
        }
        for (const Box& bx : boxes) {
          double t0 = 0, t1 = t;
          int axis = -1;
          double sign = 0;
          bool ok = true;
          for (int a = 0; a < 3 && ok; ++a) {
            if (std::abs(d[a]) < 1e-12) {
              ok = s[a] >= bx.lo[a] && s[a] <= bx.hi[a];
              continue;
            }
            double ta = (bx.lo[a] - s[a]) / d[a], tb = (bx.hi[a] - s[a]) / d[a];
            double sg = -1;
            if (ta > tb) { std::swap(ta, tb); sg = 1; }
            if (ta > t0) { t0 = ta; axis = a; sign = sg; }
            t1 = std::min(t1, tb);
            ok = t0 <= t1;
          }
          if (ok && axis >= 0 && t0 < t) {
            t = t0; hit = true;
            n = Eigen::Vector3d::Zero();
            n[axis] = sign;
          }
        }
        if (!hit) continue;
        const Eigen::Vector3d truep = s + t * d;
        double r = t + noise(rng);
        bool out = false;
        if (p.outlier_fraction > 0 && uni(rng) < p.outlier_fraction) {
          r = 0.5 + uni(rng) * (t - 0.5) * 0.9;  // a drop/dust return in front of the surface
          out = true;
        }
        const Eigen::Vector3d q = s + r * d;
        c.push_back(q.cast<float>(), static_cast<float>(100.0 / (1.0 + t)),
                    static_cast<uint8_t>(l), 0, static_cast<uint32_t>(f),
                    static_cast<uint16_t>(b), static_cast<float>(f * 0.02));
        if (truth) {
          truth->point.push_back(truep.cast<float>());
          truth->normal.push_back(n.cast<float>());
          truth->outlier.push_back(out);
        }
      }
    }
  }
  return c;
}

/// RMS distance of points to the truth surfaces (|(p - p_true) . n_true|), skipping outliers.
inline double rms_to_surface(const Cloud& c, const Truth& t) {
  double s = 0;
  size_t m = 0;
  for (size_t i = 0; i < c.size(); ++i) {
    if (t.outlier[i]) continue;
    const double e = (c.xyz[i] - t.point[i]).dot(t.normal[i]);
    s += e * e;
    ++m;
  }
  return m ? std::sqrt(s / static_cast<double>(m)) : 0.0;
}

}  // namespace pitsense::cloud::testing
