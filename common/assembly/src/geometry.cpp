#include "pitsense/assembly/geometry.hpp"

#include <cmath>
#include <limits>

namespace pitsense::assembly {

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;

UtcTime beam_time(const msg::ScanFrame& f, double k) {
  return UtcTime{f.header.stamp.ns + std::llround(k * f.beam_dt_s * 1e9)};
}
}  // namespace

Eigen::Isometry3d extrinsic_from_xyz_rpy(const Eigen::Vector3d& xyz_m,
                                         const Eigen::Vector3d& rpy_deg) {
  Eigen::Isometry3d e = Eigen::Isometry3d::Identity();
  e.linear() = quaternion_from_ypr(rpy_deg[2] * kDeg, rpy_deg[1] * kDeg, rpy_deg[0] * kDeg)
                   .toRotationMatrix();
  e.translation() = xyz_m;
  return e;
}

std::string lidar_frame_id(const std::string& lidar_id) { return "lidar_" + lidar_id; }

msg::TFMessage mount_transforms(const std::vector<LidarMount>& mounts,
                                const std::string& base_frame, UtcTime stamp) {
  msg::TFMessage tf;
  tf.transforms.reserve(mounts.size());
  for (const auto& m : mounts) {
    msg::TransformStamped t;
    t.header.stamp = stamp;
    t.header.frame_id = base_frame;
    t.child_frame_id = lidar_frame_id(m.id);
    const Eigen::Vector3d p = m.base_to_lidar.translation();
    t.transform.translation = {p.x(), p.y(), p.z()};
    Eigen::Quaterniond q(m.base_to_lidar.rotation());
    q.normalize();
    if (q.w() < 0) q.coeffs() = -q.coeffs();
    t.transform.rotation = {q.x(), q.y(), q.z(), q.w()};
    tf.transforms.push_back(std::move(t));
  }
  return tf;
}

Eigen::Vector3d beam_direction_lidar(double scan_angle_rad) {
  return {std::cos(scan_angle_rad), std::sin(scan_angle_rad), 0.0};
}

bool frame_well_formed(const msg::ScanFrame& f) {
  if (f.echoes.empty()) return false;
  const size_t n = f.echoes[0].ranges.size();
  if (n == 0 || n > std::numeric_limits<uint16_t>::max()) return false;
  for (const auto& e : f.echoes) {
    if (e.ranges.size() != n) return false;
    if (!e.intensities.empty() && e.intensities.size() != n) return false;
  }
  if (f.echoes.size() > std::numeric_limits<uint8_t>::max()) return false;
  return std::isfinite(f.start_angle_rad) && std::isfinite(f.angle_increment_rad) &&
         std::isfinite(f.beam_dt_s) && f.beam_dt_s >= 0 && f.beam_dt_s < 1.0;
}

UtcTime frame_mid_time(const msg::ScanFrame& f) {
  const size_t n = f.echoes.empty() ? 1 : std::max<size_t>(f.echoes[0].ranges.size(), 1);
  return beam_time(f, 0.5 * static_cast<double>(n - 1));
}

UtcTime frame_end_time(const msg::ScanFrame& f) {
  const size_t n = f.echoes.empty() ? 1 : std::max<size_t>(f.echoes[0].ranges.size(), 1);
  return beam_time(f, static_cast<double>(n - 1));
}

FrameTransformer::FrameTransformer(DeskewConfig deskew, EchoPolicy echo, EdgeConfig edge)
    : deskew_(deskew), echo_(echo), edge_(edge) {
  if (deskew_.knot_spacing_beams < 1) deskew_.knot_spacing_beams = 1;
}

const FrameTransformer::DirCache& FrameTransformer::directions(uint8_t lidar,
                                                               const msg::ScanFrame& f) {
  if (cache_.size() <= lidar) cache_.resize(lidar + 1u);
  DirCache& c = cache_[lidar];
  const size_t n = f.echoes[0].ranges.size();
  if (c.count != n || c.start != f.start_angle_rad || c.inc != f.angle_increment_rad) {
    c.start = f.start_angle_rad;
    c.inc = f.angle_increment_rad;
    c.count = n;
    c.c.resize(n);
    c.s.resize(n);
    for (size_t k = 0; k < n; ++k) {
      const double a = f.start_angle_rad + static_cast<double>(k) * f.angle_increment_rad;
      c.c[k] = std::cos(a);
      c.s[k] = std::sin(a);
    }
  }
  return c;
}

FrameStatus FrameTransformer::transform(const msg::ScanFrame& f, uint8_t lidar,
                                        const LidarMount& mount, const PoseHistory& h,
                                        bool allow_extrapolation, FrameCloud* out) {
  if (!frame_well_formed(f)) return FrameStatus::kMalformed;
  const int n = static_cast<int>(f.echoes[0].ranges.size());

  // Knots: exact pose (site <- base_link, composed with the extrinsic) at selected beams.
  knot_beam_.clear();
  knot_m_.clear();
  uint32_t extrapolated = 0;
  auto add_knot = [&](int beam, UtcTime t) -> FrameStatus {
    InterpolatedPose p;
    const EvalStatus s = h.evaluate(t, allow_extrapolation, &p);
    if (s == EvalStatus::kWait || (s == EvalStatus::kEmpty && !allow_extrapolation)) {
      return FrameStatus::kWait;
    }
    if (s == EvalStatus::kRefused || s == EvalStatus::kEmpty) return FrameStatus::kRefused;
    if (s == EvalStatus::kExtrapolated) ++extrapolated;
    const Eigen::Isometry3d m = p.isometry() * mount.base_to_lidar;
    knot_beam_.push_back(beam);
    knot_m_.push_back(m.matrix().topRows<3>());
    return FrameStatus::kOk;
  };
  // Check the latest time first, so a frame waiting for poses costs one evaluation.
  if (deskew_.per_beam) {
    const int step = deskew_.knot_spacing_beams;
    if (FrameStatus s = add_knot(n - 1, beam_time(f, n - 1)); s != FrameStatus::kOk) return s;
    knot_beam_.clear();
    knot_m_.clear();
    extrapolated = 0;
    for (int k = 0; k < n - 1; k += step) {
      if (FrameStatus s = add_knot(k, beam_time(f, k)); s != FrameStatus::kOk) return s;
    }
    if (FrameStatus s = add_knot(n - 1, beam_time(f, n - 1)); s != FrameStatus::kOk) return s;
  } else {
    // Per-frame pose (the paper): the pose at the centre beam's time for every beam.
    if (FrameStatus s = add_knot(0, frame_mid_time(f)); s != FrameStatus::kOk) return s;
    knot_beam_.push_back(n);  // one segment covering every beam with the same transform
    knot_m_.push_back(knot_m_.back());
  }

  const DirCache& dir = directions(lidar, f);
  FrameCloud& o = *out;
  o.lidar = lidar;
  o.stamp = f.header.stamp;
  o.mid = frame_mid_time(f);
  o.beams = static_cast<uint32_t>(n);
  o.invalid = o.gated = 0;
  o.extrapolated_knots = extrapolated;
  const size_t n_echo = f.echoes.size();
  const size_t cap = static_cast<size_t>(n) * (echo_ == EchoPolicy::kAll ? n_echo : 1);
  o.xyz.clear();
  o.intensity.clear();
  o.echo.clear();
  o.beam.clear();
  o.dt_s.clear();
  o.xyz.reserve(cap);
  o.intensity.reserve(cap);
  o.echo.reserve(cap);
  o.beam.reserve(cap);
  o.dt_s.reserve(cap);

  const float rmin = mount.min_range_m, rmax = mount.max_range_m;
  const double dt = f.beam_dt_s;
  // The return a beam contributes under the single-echo policies (-1: none); gated and
  // invalid values are counted by the caller.
  const auto choose = [&](int k, bool* any_finite) {
    int chosen = -1;
    float best_i = -std::numeric_limits<float>::infinity();
    for (size_t e = 0; e < n_echo; ++e) {
      const float r = f.echoes[e].ranges[k];
      if (!std::isfinite(r)) continue;
      *any_finite = true;
      if (r < rmin || r > rmax) continue;
      if (echo_ == EchoPolicy::kFirst) return static_cast<int>(e);
      if (echo_ == EchoPolicy::kLast) {
        chosen = static_cast<int>(e);
      } else {  // strongest
        const auto& in = f.echoes[e].intensities;
        const float i = in.empty() ? 0.0f : in[k];
        if (chosen < 0 || i > best_i) {
          chosen = static_cast<int>(e);
          best_i = i;
        }
      }
    }
    return chosen;
  };
  // Edge returns (edge.hpp): scan-angle offsets of the beams at a silhouette.
  o.edge_beams = o.edge_moved = 0;
  bool offsets = false;
  if (edge_.enabled && echo_ != EchoPolicy::kAll) {
    edge_r_.assign(static_cast<size_t>(n), std::numeric_limits<float>::quiet_NaN());
    edge_i_.assign(static_cast<size_t>(n), 0.0f);
    bool have_rssi = true;
    for (int k = 0; k < n; ++k) {
      bool any = false;
      const int e = choose(k, &any);
      if (e < 0) continue;
      const auto& in = f.echoes[static_cast<size_t>(e)].intensities;
      have_rssi &= !in.empty();
      edge_r_[static_cast<size_t>(k)] = f.echoes[static_cast<size_t>(e)].ranges[k];
      edge_i_[static_cast<size_t>(k)] = in.empty() ? 0.0f : in[k];
    }
    if (have_rssi) {
      const EdgeStats es = edge_offsets(edge_r_, edge_i_, f.angle_increment_rad, edge_, edge_du_);
      o.edge_beams = es.edge_beams;
      o.edge_moved = es.moved;
      offsets = es.moved > 0;
    }
  }
  auto emit = [&](int k, size_t e, double r, const Eigen::Vector3d& c0, const Eigen::Vector3d& c1,
                  const Eigen::Vector3d& tr) {
    double ck = dir.c[k], sk = dir.s[k];
    if (offsets && edge_du_[static_cast<size_t>(k)] != 0.0f) {
      const double u = edge_du_[static_cast<size_t>(k)];  // rotate the beam by u in its plane
      const double cu = std::cos(u), su = std::sin(u);
      const double c2 = ck * cu - sk * su;
      sk = sk * cu + ck * su;
      ck = c2;
    }
    const Eigen::Vector3d p = tr + r * (ck * c0 + sk * c1);
    o.xyz.push_back(p.cast<float>());
    const auto& in = f.echoes[e].intensities;
    o.intensity.push_back(in.empty() ? 0.0f : in[k]);
    o.echo.push_back(static_cast<uint8_t>(e));
    o.beam.push_back(static_cast<uint16_t>(k));
    o.dt_s.push_back(static_cast<float>(k * dt));
  };

  const size_t segs = knot_beam_.size() - 1;
  for (size_t j = 0; j < std::max<size_t>(segs, 1); ++j) {
    const int ka = knot_beam_[j];
    const int kb = segs == 0 ? ka + 1 : knot_beam_[j + 1];
    const auto& ma = knot_m_[j];
    const auto& mb = segs == 0 ? knot_m_[j] : knot_m_[j + 1];
    const Eigen::Matrix<double, 3, 4> dm = mb - ma;
    const double inv = 1.0 / static_cast<double>(kb - ka);
    const bool last_seg = (j + 1 >= segs);
    const int kend = std::min(last_seg ? kb + 1 : kb, n);
    for (int k = ka; k < kend; ++k) {
      const double a = static_cast<double>(k - ka) * inv;
      const Eigen::Vector3d c0 = ma.col(0) + a * dm.col(0);
      const Eigen::Vector3d c1 = ma.col(1) + a * dm.col(1);
      const Eigen::Vector3d tr = ma.col(3) + a * dm.col(3);
      if (echo_ == EchoPolicy::kAll) {
        for (size_t e = 0; e < n_echo; ++e) {
          const float r = f.echoes[e].ranges[k];
          if (!std::isfinite(r)) {
            ++o.invalid;
          } else if (r < rmin || r > rmax) {
            ++o.gated;
          } else {
            emit(k, e, r, c0, c1, tr);
          }
        }
        continue;
      }
      bool any_finite = false;
      const int chosen = choose(k, &any_finite);
      if (chosen >= 0) {
        emit(k, static_cast<size_t>(chosen), f.echoes[chosen].ranges[k], c0, c1, tr);
      } else if (any_finite) {
        ++o.gated;
      } else {
        ++o.invalid;
      }
    }
  }
  return FrameStatus::kOk;
}

}  // namespace pitsense::assembly
