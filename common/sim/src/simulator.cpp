#include "pitsense/sim/simulator.hpp"

namespace pitsense::sim {

Simulator::Simulator(Scene scene) : scene_(std::move(scene)) {
  world_ = std::make_unique<World>(scene_);
  traj_ = std::make_unique<Trajectory>(scene_);
  for (size_t i = 0; i < scene_.lidars.size(); ++i) {
    lidars_.push_back(std::make_unique<LidarModel>(scene_, static_cast<int>(i), *world_, *traj_));
  }
  gnss_ = std::make_unique<GnssModel>(scene_, *traj_);
  end_ = scene_.start_utc + Duration::from_seconds(scene_.duration_s);
  next_frame_.assign(lidars_.size(), 0);
  pending_frame_.resize(lidars_.size());
}

std::optional<Event> Simulator::next() {
  if (!pending_gnss_) pending_gnss_ = gnss_->next();
  for (size_t i = 0; i < lidars_.size(); ++i) {
    if (!pending_frame_[i]) {
      // Cheap check on the arrival lower bound before ray casting a frame past the end.
      if (lidars_[i]->frame_start(next_frame_[i]) + Duration::from_seconds(scene_.sync.latency_s) < end_) {
        pending_frame_[i] = lidars_[i]->scan(next_frame_[i]++);
      }
    }
  }
  // Earliest of the pending events; ties: GNSS first, then LiDAR index order.
  int best = -1;
  UtcTime t = pending_gnss_->output_utc;
  for (size_t i = 0; i < lidars_.size(); ++i) {
    if (pending_frame_[i] && pending_frame_[i]->arrival_utc < t) {
      t = pending_frame_[i]->arrival_utc;
      best = static_cast<int>(i);
    }
  }
  if (t >= end_) return std::nullopt;
  Event ev;
  ev.emit_utc = t;
  if (best < 0) {
    ev.kind = Event::Kind::kGnss;
    ev.gnss = *pending_gnss_;
    pending_gnss_.reset();
  } else {
    ev.kind = Event::Kind::kLidar;
    ev.frame = std::move(*pending_frame_[static_cast<size_t>(best)]);
    pending_frame_[static_cast<size_t>(best)].reset();
  }
  return ev;
}

}  // namespace pitsense::sim
