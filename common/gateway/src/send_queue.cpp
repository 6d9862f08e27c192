#include "pitsense/gateway/send_queue.hpp"

#include <cassert>

namespace pitsense::gateway {

PushResult SendQueue::push(OutMessage m) {
  return push(std::move(m), [](const OutMessage&) {});
}

OutMessage SendQueue::pop() {
  assert(!q_.empty());
  OutMessage m = std::move(q_.front());
  q_.pop_front();
  bytes_ -= m.bytes();
  if (m.control) --control_;
  return m;
}

}  // namespace pitsense::gateway
