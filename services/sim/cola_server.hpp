// CoLa TCP server for one simulated LiDAR (direct-driver mode, DESIGN §6). Answers the
// driver's command sequence (SetAccessMode, LMPscancfg, LMDscandata subscribe/poll, Run,
// LMCstartmeas/stopmeas; anything else gets sFA) in the dialect the client speaks, and
// streams sSN LMDscandata to a subscribed client. One client at a time; single-threaded:
// the caller polls it.
#pragma once

#include <optional>
#include <string>

#include "pitsense/codec/cola.hpp"
#include "pitsense/io/socket.hpp"

namespace pitsense::sim_service {

class ColaServer {
 public:
  static Result<ColaServer> bind(const io::Endpoint& at, uint32_t scan_frequency_x100_hz, uint32_t step_1e4deg);
  /// Accepts a client / handles pending requests without blocking (timeout_ms 0) or waiting up to timeout_ms.
  void poll(int timeout_ms);
  /// Streams one scan to a subscribed client; the last scan is kept for polls.
  void publish(const codec::cola::ScanData& scan);
  [[nodiscard]] bool subscribed() const { return subscribed_; }
  [[nodiscard]] uint16_t port() const { return listener_.local_port(); }
  [[nodiscard]] uint64_t frames_sent() const { return frames_sent_; }

 private:
  ColaServer(io::TcpListener l, uint32_t f, uint32_t s) : listener_(std::move(l)), freq_(f), step_(s) {}
  void handle(const codec::cola::FramedTelegram& t);
  void send(const std::vector<uint8_t>& bytes);
  void drop();

  io::TcpListener listener_;
  std::optional<io::TcpStream> client_;
  codec::cola::Framer framer_;
  codec::cola::Dialect dialect_ = codec::cola::Dialect::B;
  bool subscribed_ = false;
  uint32_t freq_, step_;
  std::optional<codec::cola::ScanData> last_;
  uint64_t frames_sent_ = 0;
};

}  // namespace pitsense::sim_service
