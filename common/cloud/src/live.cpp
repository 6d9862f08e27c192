// The live cloud: the local stages of the conditioning chain, run frame by frame (live.hpp).
#include "pitsense/cloud/live.hpp"

#include <algorithm>
#include <utility>

namespace pitsense::cloud {

const char* to_string(LiveAdd a) {
  switch (a) {
    case LiveAdd::kAccepted:
      return "accepted";
    case LiveAdd::kOutOfOrder:
      return "out_of_order";
    case LiveAdd::kDuplicate:
      return "duplicate";
    case LiveAdd::kLate:
      return "late";
  }
  return "?";
}

Result<LiveConditioner> LiveConditioner::create(const ChainConfig& sweep_chain, LiveParams params) {
  if (params.window.ns <= 0) return make_error("config", "live window must be > 0", "window_s");
  if (params.reorder_frames < 0) {
    return make_error("config", "reorder_frames must be >= 0", "reorder_frames");
  }
  ChainConfig c = sweep_chain;
  c.stages.clear();
  const int w = std::max(0, c.neighbours.window_frames);
  int context = 0;
  for (Stage s : sweep_chain.stages) {
    if (s == Stage::kStatisticalOutliers) {
      c.stages.push_back(s);
      context += 2 * w;
    } else if (s == Stage::kBilateral) {
      c.stages.push_back(s);
      context += 2 * w * std::max(0, c.bilateral.iterations);
    }
  }
  // A context cloud is a few frames: the range-image window is what the sweep gets (an
  // organized sweep is far denser than the kd-tree fallback's bound), so ask for it outright.
  if (c.neighbours.mode == NeighbourOptions::Mode::kAuto) {
    c.neighbours.mode = NeighbourOptions::Mode::kOrganized;
  }
  return LiveConditioner(std::move(c), params, context);
}

LiveConditioner::LiveConditioner(ChainConfig chain, LiveParams params, int context)
    : chain_(std::move(chain)), params_(params), context_(context) {}

LiveAdd LiveConditioner::add_frame(LiveFrame f) {
  ++n_.frames_received;
  Lane& lane = lanes_[f.lidar];
  if (lane.seen && f.seq <= lane.newest && f.stamp > lane.newest_stamp) {
    ++n_.renumbered;
    lane = Lane{};
  }
  // Inserting a frame changes the frames within context_ of it: refused once any is final.
  if (lane.final_below != INT64_MIN && f.seq - context_ < lane.final_below) {
    ++n_.frames_late;
    return LiveAdd::kLate;
  }
  if (lane.frames.count(f.seq) > 0) {
    ++n_.frames_duplicate;
    return LiveAdd::kDuplicate;
  }
  LiveAdd result = LiveAdd::kAccepted;
  if (lane.seen && f.seq < lane.newest) {
    ++n_.frames_out_of_order;
    if (n_.frames_missing > 0) --n_.frames_missing;  // it filled a hole counted before
    result = LiveAdd::kOutOfOrder;
  } else if (lane.seen && f.seq > lane.newest + 1) {
    ++n_.gaps;
    n_.frames_missing += static_cast<uint64_t>(f.seq - lane.newest - 1);
  }
  if (!lane.seen || f.seq > lane.newest) {
    lane.newest = f.seq;
    lane.newest_stamp = f.stamp;
  }
  lane.seen = true;
  lane.dirty = true;
  if (!have_stamp_ || f.stamp > newest_stamp_) newest_stamp_ = f.stamp;
  have_stamp_ = true;
  Slot slot;
  slot.stamp = f.stamp;
  slot.raw = std::move(f.points);
  const size_t n = slot.raw.size();
  slot.raw.lidar.assign(n, f.lidar);
  slot.raw.frame.assign(n, 0);
  slot.raw.organized = true;
  lane.frames.emplace(f.seq, std::move(slot));
  ++n_.frames_accepted;
  return result;
}

Status LiveConditioner::update() {
  ++n_.updates;
  Status status = Ok{};
  for (auto& [lidar, lane] : lanes_) {
    if (!lane.dirty) continue;
    lane.dirty = false;
    if (Status s = update_lane(lidar, lane); !s.ok()) status = s;
    evict(lane);
  }
  return status;
}

Status LiveConditioner::update_lane(uint8_t lidar, Lane& lane) {
  // The oldest frame that is not final, and the context before it.
  auto first = lane.frames.begin();
  while (first != lane.frames.end() && first->second.final) ++first;
  if (first == lane.frames.end()) return Ok{};
  const int64_t lo = first->first;
  const int64_t ctx_lo = lo - context_;
  Cloud ctx;
  ctx.organized = true;
  size_t total = 0;
  for (auto it = lane.frames.lower_bound(ctx_lo); it != lane.frames.end(); ++it) {
    total += it->second.raw.size();
  }
  ctx.reserve(total);
  for (auto it = lane.frames.lower_bound(ctx_lo); it != lane.frames.end(); ++it) {
    const Cloud& r = it->second.raw;
    const auto rel = static_cast<uint32_t>(it->first - ctx_lo);
    for (size_t i = 0; i < r.size(); ++i) {
      ctx.push_back(r.xyz[i], r.intensity[i], lidar, r.echo[i], rel, r.beam[i], r.time_offset[i]);
    }
  }
  auto out = run_chain(std::move(ctx), chain_);
  if (!out.ok()) {
    ++n_.chain_errors;
    return out.error();
  }
  const Cloud& c = out->cloud;
  // Split the output (order kept by every live stage) back into the frames from lo on.
  for (auto it = first; it != lane.frames.end(); ++it) {
    it->second.out = Cloud{};
    it->second.out.organized = true;
    it->second.conditioned = true;
    ++n_.frames_conditioned;
  }
  auto it = first;
  for (size_t i = 0; i < c.size(); ++i) {
    const int64_t seq = ctx_lo + static_cast<int64_t>(c.frame[i]);
    if (seq < lo) continue;
    while (it != lane.frames.end() && it->first < seq) ++it;
    if (it == lane.frames.end()) break;
    if (it->first != seq) continue;  // cannot happen: the chain keeps frame numbers
    it->second.out.push_back(c.xyz[i], c.intensity[i], lidar, c.echo[i],
                             static_cast<uint32_t>(seq), c.beam[i], c.time_offset[i]);
  }
  n_.points_conditioned += c.size();
  // Final: every frame within context_ after it has arrived or will be refused as late.
  const int64_t final_below = lane.newest - context_ - params_.reorder_frames + 1;
  for (auto f = first; f != lane.frames.end() && f->first < final_below; ++f) {
    if (!f->second.final) {
      f->second.final = true;
      ++n_.frames_final;
    }
  }
  lane.final_below = std::max(lane.final_below, final_below);
  return Ok{};
}

void LiveConditioner::evict(Lane& lane) {
  // Raw points are needed as context down to final_below - context_; conditioned points while
  // the frame is in the window.
  const UtcTime oldest = newest_stamp_ - params_.window;
  for (auto it = lane.frames.begin(); it != lane.frames.end();) {
    const bool needed_raw =
        lane.final_below == INT64_MIN || it->first >= lane.final_below - context_;
    if (!needed_raw && it->second.final && it->second.stamp < oldest) {
      it = lane.frames.erase(it);
    } else {
      ++it;
    }
  }
}

Cloud LiveConditioner::window(UtcTime* stamp) const {
  struct Ref {
    UtcTime stamp;
    uint8_t lidar;
    const Cloud* c;
  };
  std::vector<Ref> refs;
  const UtcTime oldest = newest_stamp_ - params_.window;
  size_t total = 0;
  for (const auto& [lidar, lane] : lanes_) {
    for (const auto& [seq, s] : lane.frames) {
      if (!s.conditioned || s.stamp < oldest) continue;
      refs.push_back(Ref{s.stamp, lidar, &s.out});
      total += s.out.size();
    }
  }
  std::stable_sort(refs.begin(), refs.end(), [](const Ref& a, const Ref& b) {
    return a.stamp < b.stamp || (a.stamp == b.stamp && a.lidar < b.lidar);
  });
  Cloud w;
  w.organized = true;
  w.reserve(total);
  const UtcTime base = refs.empty() ? newest_stamp_ : refs.front().stamp;
  if (stamp) *stamp = base;
  for (const Ref& r : refs) {
    const double off = (r.stamp - base).seconds();
    const Cloud& c = *r.c;
    for (size_t i = 0; i < c.size(); ++i) {
      w.push_back(c.xyz[i], c.intensity[i], c.lidar[i], c.echo[i], c.frame[i], c.beam[i],
                  static_cast<float>(off + c.time_offset[i]));
    }
  }
  return w;
}

const Cloud* LiveConditioner::frame_points(uint8_t lidar, int64_t seq) const {
  auto l = lanes_.find(lidar);
  if (l == lanes_.end()) return nullptr;
  auto f = l->second.frames.find(seq);
  if (f == l->second.frames.end() || !f->second.conditioned) return nullptr;
  return &f->second.out;
}

bool LiveConditioner::is_final(uint8_t lidar, int64_t seq) const {
  auto l = lanes_.find(lidar);
  if (l == lanes_.end()) return false;
  auto f = l->second.frames.find(seq);
  return f != l->second.frames.end() && f->second.final;
}

}  // namespace pitsense::cloud
