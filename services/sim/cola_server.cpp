#include "cola_server.hpp"


namespace pitsense::sim_service {
namespace cola = codec::cola;

Result<ColaServer> ColaServer::bind(const io::Endpoint& at, uint32_t f, uint32_t s) {
  auto l = io::TcpListener::bind(at);
  if (!l) return l.error();
  return ColaServer(std::move(l.value()), f, s);
}

void ColaServer::drop() {
  client_.reset();
  framer_ = cola::Framer();
  subscribed_ = false;
}

void ColaServer::send(const std::vector<uint8_t>& bytes) {
  if (!client_) return;
  if (!client_->write_all(bytes, 500)) drop();
}

void ColaServer::poll(int timeout_ms) {
  if (!client_) {
    auto s = listener_.accept(timeout_ms);
    if (!s || s->fd() < 0) return;
    client_ = std::move(s.value());
    framer_ = cola::Framer();
    subscribed_ = false;
    timeout_ms = 0;
  }
  uint8_t buf[4096];
  for (int guard = 0; guard < 64 && client_; ++guard) {
    auto n = client_->read(buf, guard == 0 ? timeout_ms : 0);
    if (!n) {
      drop();
      return;
    }
    if (*n == 0) break;
    framer_.push(std::span<const uint8_t>(buf, *n));
    while (auto t = framer_.pop()) {
      if (t->ok()) handle(t->value());
    }
  }
}

void ColaServer::handle(const cola::FramedTelegram& t) {
  dialect_ = t.dialect;
  auto cmd = cola::decode_command(t.bytes);
  if (!cmd) {
    auto raw = cola::decode_telegram(t.bytes);
    const bool method = raw && raw->type == cola::CommandType::sMN;
    // sFA 2: method unknown; 3: variable unknown (what a real LMS answers, fixtures/sick).
    send(cola::encode_command(cola::ErrorAnswer{static_cast<uint16_t>(method ? 2 : 3)}, dialect_));
    return;
  }
  std::visit(
      [&](const auto& c) {
        using T = std::decay_t<decltype(c)>;
        if constexpr (std::is_same_v<T, cola::SetAccessModeRequest>) {
          send(cola::encode_command(cola::SetAccessModeAnswer{true}, dialect_));
        } else if constexpr (std::is_same_v<T, cola::ScanConfigRequest>) {
          cola::ScanConfigAnswer a;
          a.scan_frequency_x100_hz = freq_;
          a.sectors.push_back(cola::ScanSector{step_, -50000, 1850000});
          send(cola::encode_command(a, dialect_));
        } else if constexpr (std::is_same_v<T, cola::ScanDataSubscribe>) {
          subscribed_ = c.enable;
          send(cola::encode_command(cola::ScanDataSubscribeAnswer{c.enable}, dialect_));
        } else if constexpr (std::is_same_v<T, cola::RunRequest>) {
          send(cola::encode_command(cola::RunAnswer{true}, dialect_));
        } else if constexpr (std::is_same_v<T, cola::StartMeasurementRequest>) {
          send(cola::encode_command(cola::StartMeasurementAnswer{0}, dialect_));
        } else if constexpr (std::is_same_v<T, cola::StopMeasurementRequest>) {
          send(cola::encode_command(cola::StopMeasurementAnswer{0}, dialect_));
        } else if constexpr (std::is_same_v<T, cola::ScanDataPoll>) {
          if (last_) {
            cola::ScanData s = *last_;
            s.is_answer = true;
            send(cola::encode_scandata(s, dialect_));
          } else {
            send(cola::encode_command(cola::ErrorAnswer{3}, dialect_));
          }
        } else {
          send(cola::encode_command(cola::ErrorAnswer{2}, dialect_));
        }
      },
      cmd.value());
}

void ColaServer::publish(const cola::ScanData& scan) {
  last_ = scan;
  if (!client_ || !subscribed_) return;
  send(cola::encode_scandata(scan, dialect_));
  if (client_) ++frames_sent_;
}

}  // namespace pitsense::sim_service
