#include "pitsense/assembly/sweep_assembler.hpp"

#include <algorithm>
#include <cmath>
#include <set>

namespace pitsense::assembly {

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr size_t kRecentStamps = 64;
}  // namespace

const char* to_string(SweepEnd e) {
  switch (e) {
    case SweepEnd::kReversal:
      return "reversal";
    case SweepEnd::kDwell:
      return "dwell";
    case SweepEnd::kMaxDuration:
      return "max_duration";
    case SweepEnd::kMaxSpan:
      return "max_span";
    case SweepEnd::kIdle:
      return "idle";
    case SweepEnd::kFlush:
      return "flush";
    case SweepEnd::kStop:
      return "stop";
  }
  return "?";
}

std::vector<FieldError> SweepAssembler::check(const AssemblerConfig& c) {
  std::vector<FieldError> err;
  auto bad = [&](std::string key, std::string reason) { err.push_back({std::move(key), std::move(reason)}); };
  if (c.lidars.empty()) bad("lidars", "at least one LiDAR is required");
  if (c.lidars.size() > 255) bad("lidars", "at most 255 LiDARs");
  std::set<std::string> ids;
  for (size_t i = 0; i < c.lidars.size(); ++i) {
    const auto& l = c.lidars[i];
    const std::string where = "lidars[" + std::to_string(i) + "]";
    if (l.id.empty()) bad(where + ".id", "empty");
    if (!ids.insert(l.id).second) bad(where + ".id", "duplicate id '" + l.id + "'");
    if (!(l.min_range_m >= 0) || !(l.max_range_m > l.min_range_m)) {
      bad(where, "need 0 <= min_range_m < max_range_m");
    }
  }
  for (auto& e : assembly::check(c.interpolation)) err.push_back(std::move(e));
  if (c.deskew.knot_spacing_beams < 1) bad("deskew.knot_spacing_beams", "must be >= 1");
  if (!(c.sweep.reversal_hysteresis_deg > 0)) bad("sweep.reversal_hysteresis_deg", "must be > 0");
  if (!(c.sweep.dwell_band_deg > 0)) bad("sweep.dwell_band_deg", "must be > 0");
  if (c.sweep.dwell_min.ns <= 0) bad("sweep.dwell_min_s", "must be > 0");
  if (c.sweep.min_duration.ns < 0) bad("sweep.min_duration_s", "negative");
  if (c.sweep.max_duration.ns <= 0) bad("sweep.max_duration_s", "must be > 0");
  if (!(c.sweep.max_yaw_span_deg > 0)) bad("sweep.max_yaw_span_deg", "must be > 0");
  if (c.sweep.idle_timeout.ns <= 0) bad("sweep.idle_timeout_s", "must be > 0");
  if (c.max_pose_wait.ns < 0) bad("queues.max_pose_wait_s", "negative");
  if (!(c.sweep.stop_rate_deg_s >= 0)) bad("sweep.stop_rate_deg_s", "must be >= 0");
  if (c.sweep.stop_rate_deg_s > 0 && c.sweep.stop_rate_window.ns <= 0) {
    bad("sweep.stop_rate_window_s", "must be > 0");
  }
  if (c.sweep.stop_hold.ns < 0) bad("sweep.stop_hold_s", "negative");
  if (c.max_live_frames < 1) bad("queues.max_live_frames", "must be >= 1");
  if (c.interpolation.method == InterpolationMethod::kLocalFit &&
      c.max_pose_wait <= c.interpolation.fit_window) {
    bad("queues.max_pose_wait_s",
        "must exceed interpolation.fit_window_s (a frame's poses are final only once a sample "
        "later than its last beam + fit_window_s has arrived)");
  }
  if (c.max_waiting_frames < 1 || c.max_pending_frames < 1 || c.max_output_sweeps < 1) {
    bad("queues", "bounds must be >= 1");
  }
  return err;
}

Result<SweepAssembler> SweepAssembler::create(AssemblerConfig c) {
  if (const auto err = check(c); !err.empty()) return make_error("config", to_lines(err));
  return SweepAssembler(std::move(c));
}

SweepAssembler::SweepAssembler(AssemblerConfig config)
    : config_(std::move(config)),
      history_(config_.interpolation),
      live_history_([&] {
        InterpolationConfig l = config_.interpolation;
        l.method = InterpolationMethod::kLinear;
        return l;
      }()),
      transformer_(config_.deskew, config_.echo, config_.edge),
      lidars_(config_.lidars.size()) {}

int SweepAssembler::lidar_index(const std::string& id) const {
  for (size_t i = 0; i < config_.lidars.size(); ++i) {
    if (config_.lidars[i].id == id) return static_cast<int>(i);
  }
  return -1;
}

std::vector<Sweep> SweepAssembler::take_sweeps() {
  std::vector<Sweep> v;
  v.reserve(out_.size());
  for (auto& s : out_) v.push_back(std::move(s));
  out_.clear();
  return v;
}

std::vector<LiveFrameOut> SweepAssembler::take_live_frames() {
  std::vector<LiveFrameOut> v;
  v.reserve(live_out_.size());
  for (auto& f : live_out_) v.push_back(std::move(f));
  live_out_.clear();
  return v;
}

bool SweepAssembler::live_stalled(SteadyTime now) const {
  if (!config_.live.enabled) return false;
  return std::any_of(waiting_.begin(), waiting_.end(), [&](const Waiting& w) {
    return !w.live_done && now - w.arrived >= config_.live.stall_warn;
  });
}

void SweepAssembler::push_live(LiveFrameOut f) {
  ++counters_.live_frames;
  live_out_.push_back(std::move(f));
  while (live_out_.size() > config_.max_live_frames) {
    live_out_.pop_front();
    ++counters_.live_frames_dropped;
  }
}

void SweepAssembler::add_pose(const PoseSample& pose, SteadyTime now) {
  ++counters_.poses_received;
  if (config_.live.enabled) (void)live_history_.push(pose);
  switch (history_.push(pose)) {
    case PushResult::kDuplicate:
      ++counters_.poses_duplicate;
      break;
    case PushResult::kOutOfOrder:
      ++counters_.poses_out_of_order;
      break;
    case PushResult::kAccepted:
      segment(history_.back(), now);
      break;
  }
  poll(now);
}

void SweepAssembler::add_frame(const msg::ScanFrame& f, SteadyTime now) {
  ++counters_.frames_received;
  have_frame_arrival_ = true;
  last_frame_arrival_ = now;
  std::string id = f.lidar_id;
  if (id.empty() && f.header.frame_id.rfind("lidar_", 0) == 0) id = f.header.frame_id.substr(6);
  const int idx = lidar_index(id);
  if (idx < 0) {
    ++counters_.frames_unknown_lidar;
    poll(now);
    return;
  }
  if (!frame_well_formed(f)) {
    ++counters_.frames_malformed;
    poll(now);
    return;
  }
  LidarState& ls = lidars_[idx];
  if (std::find(ls.recent.begin(), ls.recent.end(), f.header.stamp) != ls.recent.end()) {
    ++counters_.frames_duplicate;
    poll(now);
    return;
  }
  ls.recent.push_back(f.header.stamp);
  if (ls.recent.size() > kRecentStamps) ls.recent.pop_front();
  const UtcTime mid = frame_mid_time(f);
  if (ls.seen && f.header.stamp < ls.newest_stamp) ++counters_.frames_out_of_order;
  if (have_emitted_ && mid < emitted_until_) {
    ++counters_.frames_late;
    poll(now);
    return;
  }
  // Frame number: the newest frame's, plus scan periods from its stamp (a lost frame leaves a
  // hole; drift between the stamps and the nominal period does not accumulate).
  int64_t seq = 0;
  if (ls.seen) {
    const double period = f.scan_period_s > 0 ? f.scan_period_s : 1.0;
    seq = ls.newest_seq + std::llround((f.header.stamp - ls.newest_stamp).seconds() / period);
  }
  if (!ls.seen || f.header.stamp > ls.newest_stamp) {
    ls.newest_stamp = f.header.stamp;
    ls.newest_mid = mid;
    ls.newest_seq = seq;
  }
  ls.seen = true;
  waiting_.push_back(Waiting{f, static_cast<uint8_t>(idx), mid, now, false, seq});
  process_waiting(now, false);
  while (waiting_.size() > config_.max_waiting_frames) {
    waiting_.pop_front();
    ++counters_.frames_dropped_overflow;
  }
  emit_ready(now);
}

void SweepAssembler::poll(SteadyTime now) {
  process_waiting(now, false);
  emit_ready(now);
}

void SweepAssembler::flush(SteadyTime now) {
  process_waiting(now, true);
  while (!cuts_.empty()) {
    const Cut c = cuts_.front();
    cuts_.pop_front();
    if (have_emitted_ && c.t <= emitted_until_) continue;
    emit(c.t, c.yaw_rad, c.reason, false);
  }
  if (!pending_.empty()) {
    emit(UtcTime{}, history_.empty() ? last_cut_yaw_ : history_.back().yaw_rad, SweepEnd::kFlush,
         true);
  }
}

// Sweep boundaries from the yaw of base_link (see the OVERVIEW in the header).
void SweepAssembler::segment(const PoseSample& s, SteadyTime now) {
  Segmenter& g = seg_;
  const double yaw = s.yaw_rad;
  if (!g.started) {
    g.started = true;
    g.start = g.extreme_t = g.anchor_t = s.stamp;
    g.start_yaw = g.extreme_yaw = g.anchor_yaw = yaw;
    g.anchor_n = 1;
    g.dir = 0;
    g.in_dwell = false;
    last_cut_yaw_ = yaw;
    return;
  }
  const SweepRules& r = config_.sweep;
  const double hyst = r.reversal_hysteresis_deg * kDeg;
  const double band = r.dwell_band_deg * kDeg;
  bool cut = false;
  if (std::abs(yaw - g.anchor_yaw) > band) {
    if (g.in_dwell) {  // the dwell ends: its cut is already made; track the next move afresh
      g.in_dwell = false;
      g.dir = 0;
      g.extreme_yaw = yaw;
      g.extreme_t = s.stamp;
    }
    g.anchor_yaw = yaw;
    g.anchor_t = s.stamp;
    g.anchor_n = 1;
  } else {
    ++g.anchor_n;
    g.anchor_yaw += (yaw - g.anchor_yaw) / g.anchor_n;
    if (!g.in_dwell && s.stamp - g.anchor_t >= r.dwell_min) {
      g.in_dwell = true;
      push_cut(g.anchor_t, g.anchor_yaw, SweepEnd::kDwell, now);
      g.dir = 0;
      cut = true;
    }
  }
  if (g.in_dwell) {
    g.extreme_yaw = yaw;  // standing still: no reversal until the dwell ends
    g.extreme_t = s.stamp;
  } else if (!cut) {
    if (g.dir == 0) {
      if (std::abs(yaw - g.extreme_yaw) > hyst) {
        g.dir = yaw > g.extreme_yaw ? 1 : -1;
        g.extreme_yaw = yaw;
        g.extreme_t = s.stamp;
      }
    } else if (g.dir * (yaw - g.extreme_yaw) > 0) {
      g.extreme_yaw = yaw;
      g.extreme_t = s.stamp;
    } else if (g.dir * (g.extreme_yaw - yaw) > hyst) {
      push_cut(g.extreme_t, g.extreme_yaw, SweepEnd::kReversal, now);
      g.dir = -g.dir;
      g.extreme_yaw = yaw;
      g.extreme_t = s.stamp;
      cut = true;
    }
  }
  // The stop rule sees every sample (its rate window), whatever the other rules did.
  if (r.stop_rate_deg_s > 0 && segment_stop(s, now)) cut = true;
  if (!cut) {
    if (s.stamp - g.start >= r.max_duration) {
      push_cut(s.stamp, yaw, SweepEnd::kMaxDuration, now);
    } else if (std::abs(yaw - g.start_yaw) >= r.max_yaw_span_deg * kDeg) {
      push_cut(s.stamp, yaw, SweepEnd::kMaxSpan, now);
    }
  }
}

// Early end: |yaw rate| below the threshold for stop_hold -> one cut where the first still
// window began (the yaw change over [t - window, t] is the rate's measure, so that window's
// start is where the swing was last seen moving faster).
bool SweepAssembler::segment_stop(const PoseSample& s, SteadyTime now) {
  Segmenter& g = seg_;
  const SweepRules& r = config_.sweep;
  auto& q = g.rate_samples;
  q.emplace_back(s.stamp, s.yaw_rad);
  while (q.size() > 2 && s.stamp - q[1].first >= r.stop_rate_window) q.pop_front();
  const Duration span = s.stamp - q.front().first;
  if (q.size() < 2 || span < r.stop_rate_window) return false;  // no full window yet
  const double rate = std::abs(s.yaw_rad - q.front().second) / span.seconds() / kDeg;
  const bool still = rate < r.stop_rate_deg_s;
  if (!g.stopped) {
    if (!still) {
      g.still_pending = false;
      return false;
    }
    if (!g.still_pending) {
      g.still_pending = true;
      g.still_since = s.stamp;
      g.still_cut_t = q.front().first;
      g.still_cut_yaw = q.front().second;
    }
    if (s.stamp - g.still_since < r.stop_hold) return false;
    g.stopped = true;
    g.moving_pending = false;
    push_cut(g.still_cut_t, g.still_cut_yaw, SweepEnd::kStop, now);
    return true;
  }
  if (still) {
    g.moving_pending = false;
    return false;
  }
  if (!g.moving_pending) {
    g.moving_pending = true;
    g.moving_since = s.stamp;
  }
  if (s.stamp - g.moving_since >= r.stop_hold) {
    g.stopped = false;
    g.still_pending = false;
  }
  return false;
}

void SweepAssembler::push_cut(UtcTime t, double yaw, SweepEnd reason, SteadyTime now) {
  const bool motion =
      reason == SweepEnd::kReversal || reason == SweepEnd::kDwell || reason == SweepEnd::kStop;
  if (motion && seg_.have_cut && t - seg_.last_cut_t < config_.sweep.min_duration) {
    ++counters_.cuts_suppressed;
    return;
  }
  seg_.start = t;
  seg_.start_yaw = yaw;
  seg_.have_cut = true;
  seg_.last_cut_t = t;
  if (have_emitted_ && t <= emitted_until_) return;
  if (!cuts_.empty() && t <= cuts_.back().t) return;
  switch (reason) {
    case SweepEnd::kReversal:
      ++counters_.cuts_reversal;
      break;
    case SweepEnd::kDwell:
      ++counters_.cuts_dwell;
      break;
    case SweepEnd::kMaxDuration:
      ++counters_.cuts_max_duration;
      break;
    case SweepEnd::kMaxSpan:
      ++counters_.cuts_max_span;
      break;
    case SweepEnd::kStop:
      ++counters_.cuts_stop;
      break;
    default:
      break;
  }
  cuts_.push_back(Cut{t, yaw, reason, now});
}

void SweepAssembler::process_waiting(SteadyTime now, bool force) {
  for (auto it = waiting_.begin(); it != waiting_.end();) {
    const bool expired = force || now - it->arrived >= config_.max_pose_wait;
    FrameCloud fc;
    const LidarMount& mount = config_.lidars[it->lidar];
    if (config_.live.enabled && config_.live.bracketing && !it->live_done) {
      // The live path: as soon as the samples bracketing every beam exist, never extrapolated.
      FrameCloud lc;
      if (transformer_.transform(it->frame, it->lidar, mount, live_history_, false, &lc) ==
          FrameStatus::kOk) {
        it->live_done = true;
        push_live(LiveFrameOut{std::move(lc), it->seq, it->arrived, false});
      } else if (!it->stall_counted && now - it->arrived >= config_.live.stall_warn) {
        it->stall_counted = true;
        ++counters_.live_stalls;
      }
    }
    FrameStatus st = transformer_.transform(it->frame, it->lidar, mount, history_, false, &fc);
    if (st == FrameStatus::kRefused || (st == FrameStatus::kWait && expired)) {
      st = transformer_.transform(it->frame, it->lidar, mount, history_, true, &fc);
    }
    if (st == FrameStatus::kWait) {
      if (!it->waited) {
        it->waited = true;
        ++counters_.frames_waited;
      }
      ++it;
      continue;
    }
    if (st == FrameStatus::kRefused) {
      ++counters_.frames_extrapolation_refused;
    } else if (st == FrameStatus::kMalformed) {
      ++counters_.frames_malformed;
    } else if (have_emitted_ && fc.mid < emitted_until_) {
      ++counters_.frames_late;
    } else {
      ++counters_.frames_assembled;
      if (fc.extrapolated_knots > 0) ++counters_.frames_extrapolated;
      if (config_.live.enabled && !it->live_done) {
        // Unbracketed until now (a pose stall, or bracketing off): the sweep path's pose,
        // extrapolated at most max_extrapolation.
        if (config_.live.bracketing) ++counters_.live_frames_sweep_pose;
        push_live(LiveFrameOut{fc, it->seq, it->arrived, fc.extrapolated_knots > 0});
        it->live_done = true;
      }
      counters_.beams += fc.beams;
      counters_.points += fc.size();
      counters_.values_invalid += fc.invalid;
      counters_.values_gated += fc.gated;
      counters_.edge_beams += fc.edge_beams;
      counters_.edge_moved += fc.edge_moved;
      // Ordered by (centre-beam time, LiDAR index): equal times (both LiDARs fire together)
      // must not keep their arrival order, or the point order would depend on scheduling.
      const auto pos = std::upper_bound(
          pending_.begin(), pending_.end(), fc, [](const FrameCloud& a, const FrameCloud& b) {
            return a.mid < b.mid || (a.mid == b.mid && a.lidar < b.lidar);
          });
      pending_.insert(pos, std::move(fc));
      while (pending_.size() > config_.max_pending_frames) {
        pending_.pop_front();
        ++counters_.frames_dropped_overflow;
      }
    }
    it = waiting_.erase(it);
  }
}

void SweepAssembler::emit_ready(SteadyTime now) {
  while (!cuts_.empty()) {
    const Cut c = cuts_.front();
    if (have_emitted_ && c.t <= emitted_until_) {
      cuts_.pop_front();
      continue;
    }
    const bool waiting_before = std::any_of(waiting_.begin(), waiting_.end(),
                                            [&](const Waiting& w) { return w.mid < c.t; });
    if (waiting_before) break;
    const bool timed_out = now - c.detected >= config_.max_pose_wait;
    bool all_past = true;
    for (const auto& l : lidars_) {
      if (l.seen && l.newest_mid < c.t) all_past = false;
    }
    if (!all_past && !timed_out) break;
    cuts_.pop_front();
    emit(c.t, c.yaw_rad, c.reason, false);
  }
  if (have_frame_arrival_ && now - last_frame_arrival_ >= config_.sweep.idle_timeout &&
      (!pending_.empty() || !waiting_.empty())) {
    process_waiting(now, true);
    if (!pending_.empty()) {
      emit(UtcTime{}, history_.empty() ? last_cut_yaw_ : history_.back().yaw_rad, SweepEnd::kIdle,
           true);
    }
  }
}

void SweepAssembler::emit(UtcTime end, double yaw_end, SweepEnd reason, bool all) {
  size_t count = 0;
  if (all) {
    count = pending_.size();
  } else {
    while (count < pending_.size() && pending_[count].mid < end) ++count;
  }
  if (all && count > 0) {
    UtcTime last_mid = pending_[0].mid, last_beam = pending_[0].stamp;
    for (size_t i = 0; i < count; ++i) {
      const FrameCloud& f = pending_[i];
      last_mid = std::max(last_mid, f.mid);
      const float dt_last = f.dt_s.empty() ? 0.0f : f.dt_s.back();
      last_beam = std::max(last_beam, f.stamp + Duration::from_seconds(dt_last));
    }
    end = std::max(last_beam, last_mid) + Duration{1};
    if (reason == SweepEnd::kIdle) ++counters_.cuts_idle;
    if (reason == SweepEnd::kFlush) ++counters_.cuts_flush;
  }
  if (!have_emitted_ || end > emitted_until_) emitted_until_ = end;
  have_emitted_ = true;
  const double yaw_start = last_cut_yaw_;
  last_cut_yaw_ = yaw_end;
  const bool partial_start = !next_starts_at_cut_;
  next_starts_at_cut_ = !all && count > 0;  // frames ran up to this cut
  if (all) {
    seg_.start = history_.empty() ? end : history_.newest();
    seg_.start_yaw = yaw_end;
    seg_.have_cut = false;  // the next sweep is partial: its first cut is never suppressed
  }
  if (count == 0) return;

  Sweep s;
  s.index = next_index_++;
  s.end = end;
  s.reason = reason;
  s.yaw_start_rad = yaw_start;
  s.yaw_end_rad = yaw_end;
  s.partial_start = partial_start;
  if (partial_start) ++counters_.sweeps_partial_start;
  s.frames_per_lidar.assign(config_.lidars.size(), 0);
  s.stamp = pending_[0].stamp;
  size_t points = 0;
  for (size_t i = 0; i < count; ++i) {
    s.stamp = std::min(s.stamp, pending_[i].stamp);
    points += pending_[i].size();
  }
  cloud::Cloud& c = s.cloud;
  c.organized = true;
  c.reserve(points);
  for (size_t i = 0; i < count; ++i) {
    const FrameCloud& f = pending_[i];
    const uint32_t frame_index = s.frames_per_lidar[f.lidar]++;
    const double base = (f.stamp - s.stamp).seconds();
    for (size_t k = 0; k < f.size(); ++k) {
      c.push_back(f.xyz[k], f.intensity[k], f.lidar, f.echo[k], frame_index, f.beam[k],
                  static_cast<float>(base + f.dt_s[k]));
    }
  }
  pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(count));
  ++counters_.sweeps_emitted;
  out_.push_back(std::move(s));
  while (out_.size() > config_.max_output_sweeps) {
    out_.pop_front();
    ++counters_.sweeps_dropped_overflow;
  }
}

}  // namespace pitsense::assembly
