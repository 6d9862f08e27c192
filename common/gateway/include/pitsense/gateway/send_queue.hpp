// OVERVIEW
// The per-client send queue of the gateway: bounded, so a client on a thin mine-network link
// (or one that stops reading) costs the server at most its budget and never holds up DDS or
// the other clients. Pure: no socket, no clock, no lock (the server touches a queue from its
// one network thread).
//
// Policy, applied on every push, to the messages *older* than the one pushed (the newest is
// always kept, so a client always gets the latest cloud, and the bound is budget + one message):
//   while queued bytes > max_bytes or queued messages > max_messages:
//     drop the oldest droppable message of at least large_bytes (a cloud), else
//     drop the oldest droppable message (a pose, a status), else stop.
// Control messages (advertise, status replies) are never dropped; more than max_control of
// them waiting means the client does not read at all and push() reports overflow: the server
// disconnects it. Survivors keep their order.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <string>

namespace pitsense::gateway {

struct OutMessage {
  std::string head;                            // text frame, or the 13-byte Message Data header
  std::shared_ptr<const std::string> payload;  // shared between clients (binary only)
  bool binary = false;
  bool control = false;     // never dropped
  uint32_t channel_id = 0;  // for per-channel drop counters
  [[nodiscard]] size_t bytes() const { return head.size() + (payload ? payload->size() : 0); }
};

struct SendQueueLimits {
  size_t max_bytes = 8u << 20;  // [B] queued, besides the newest message
  size_t max_messages = 256;
  size_t large_bytes = 64u << 10;  // [B] a message this big or bigger is "large"
  size_t max_control = 64;         // control messages waiting before overflow
};

struct PushResult {
  size_t dropped = 0;  // messages dropped by this push
  size_t dropped_bytes = 0;
  bool overflow = false;  // more than max_control control messages waiting
};

class SendQueue {
 public:
  explicit SendQueue(SendQueueLimits limits = {}) : limits_(limits) {}
  PushResult push(OutMessage m);
  /// The oldest message, removed; the queue must not be empty.
  OutMessage pop();
  [[nodiscard]] bool empty() const { return q_.empty(); }
  [[nodiscard]] size_t size() const { return q_.size(); }
  [[nodiscard]] size_t bytes() const { return bytes_; }
  [[nodiscard]] size_t control() const { return control_; }
  [[nodiscard]] const std::deque<OutMessage>& items() const { return q_; }
  /// Called with each message the policy drops (before it is destroyed), e.g. for counters.
  template <class F>
  PushResult push(OutMessage m, F&& on_drop);

 private:
  SendQueueLimits limits_;
  std::deque<OutMessage> q_;
  size_t bytes_ = 0;
  size_t control_ = 0;
};

template <class F>
PushResult SendQueue::push(OutMessage m, F&& on_drop) {
  PushResult r;
  bytes_ += m.bytes();
  if (m.control) ++control_;
  q_.push_back(std::move(m));
  auto over = [&] {
    return bytes_ - q_.back().bytes() > limits_.max_bytes || q_.size() - 1 > limits_.max_messages;
  };
  while (over()) {
    const size_t older = q_.size() - 1;
    size_t victim = older;
    for (size_t i = 0; i < older; ++i) {
      if (!q_[i].control && q_[i].bytes() >= limits_.large_bytes) {
        victim = i;
        break;
      }
    }
    if (victim == older) {
      for (size_t i = 0; i < older; ++i) {
        if (!q_[i].control) {
          victim = i;
          break;
        }
      }
    }
    if (victim == older) break;  // only control messages are older
    on_drop(q_[victim]);
    ++r.dropped;
    r.dropped_bytes += q_[victim].bytes();
    bytes_ -= q_[victim].bytes();
    q_.erase(q_.begin() + static_cast<std::ptrdiff_t>(victim));
  }
  r.overflow = control_ > limits_.max_control;
  return r;
}

}  // namespace pitsense::gateway
