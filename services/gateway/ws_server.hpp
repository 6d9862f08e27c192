// The gateway's network side: one TCP port that serves the viewer page over HTTP (GET /) and
// the Foxglove WebSocket protocol (any path, subprotocol foxglove.websocket.v1), on Boost.Beast
// (Debian's libboost-dev; README.md says why Beast).
// Threading: one network thread runs the io_context and owns every session; broadcast() may be
// called from any thread (it posts). A session's writes go through its own SendQueue
// (common/gateway/send_queue.hpp), so a slow or stalled client costs at most its queue budget
// and never blocks broadcast(), DDS, or the other clients.
// Bad clients: garbage (not HTTP, not the protocol, binary frames), frames over
// max_client_message_bytes, clients that do not finish the HTTP/WebSocket handshake in time,
// and sessions that stop answering pings are disconnected and counted.
#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "pitsense/core/result.hpp"
#include "pitsense/gateway/protocol.hpp"
#include "pitsense/gateway/send_queue.hpp"

namespace pitsense::gateway {

struct ServerOptions {
  std::string address = "127.0.0.1";
  uint16_t port = 8765;  // 0: any free port (tests)
  SendQueueLimits queue;
  size_t max_client_message_bytes = 65536;
  double handshake_timeout_s = 5;
  double idle_timeout_s = 30;  // no pong for this long: disconnected
  size_t max_clients = 64;
  std::string name = "pitsense-gateway";
  std::string index_html;  // served at GET / and /index.html
};

struct ServerCounters {
  uint64_t clients_connected = 0;  // now
  uint64_t clients_accepted = 0;   // WebSocket sessions opened, total
  uint64_t http_pages_served = 0;
  uint64_t http_not_found = 0;
  uint64_t rejected_garbage = 0;            // not HTTP / not the protocol / binary from client
  uint64_t rejected_oversize = 0;           // frame over max_client_message_bytes
  uint64_t rejected_handshake_timeout = 0;  // half-open: handshake not finished in time
  uint64_t rejected_idle_timeout = 0;       // stopped answering pings
  uint64_t rejected_queue_overflow = 0;     // never read its control messages
  uint64_t rejected_too_many_clients = 0;
  uint64_t messages_sent = 0, bytes_sent = 0;
  uint64_t messages_dropped = 0, bytes_dropped = 0;  // by the per-client queues
  uint64_t status_warnings_sent = 0;
  uint64_t broadcasts = 0;
  uint64_t broadcasts_dropped = 0;  // network thread behind by more than 64 messages
};

class WsServer {
 public:
  explicit WsServer(ServerOptions options);
  ~WsServer();
  WsServer(const WsServer&) = delete;
  WsServer& operator=(const WsServer&) = delete;

  /// Binds, listens and starts the network thread. Returns the bound port.
  Result<uint16_t> start(std::vector<ws::Channel> channels);
  /// Closes every session and joins the network thread; idempotent.
  void stop();
  /// Sends one message on a channel to every client subscribed to it (thread-safe, returns at
  /// once; the payload is shared, not copied per client).
  void broadcast(uint32_t channel_id, uint64_t timestamp_ns,
                 std::shared_ptr<const std::string> payload);
  [[nodiscard]] ServerCounters counters() const;

  struct Impl;

 private:
  std::shared_ptr<Impl> impl_;
  std::thread thread_;
};

}  // namespace pitsense::gateway
