// pitsense-replay-raw DIR [--rate R] [--map NAME=HOST:PORT]... [--connect-timeout S]
// Plays a raw capture (`--capture DIR` of pitsense-timesync and pitsense-pose, docs/capture.md)
// back into the services as the devices sent it: UDP streams (sync frames, NMEA) as datagrams
// to the address the service bound, TCP streams (CoLa, NMEA over TCP) from a listener at the
// address the service connects to. Device bytes keep their recorded spacing (divided by R); a
// CoLa dialogue waits at each of the client's recorded requests until the client has sent as
// many bytes. Exits 0 when every stream was played, 1 on a stream that could not be played,
// 2 on a bad argument or capture (with the file and byte offset). Ends early on SIGINT/SIGTERM.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "pitsense/codec/capture.hpp"
#include "pitsense/core/time.hpp"
#include "pitsense/io/capture.hpp"
#include "pitsense/io/signals.hpp"
#include "pitsense/io/socket.hpp"

using namespace pitsense;
namespace cap = codec::capture;
namespace fs = std::filesystem;

namespace {

struct Stream {
  std::string file;
  cap::Capture c;
  io::Endpoint to;
};

std::mutex g_out;
void say(const std::string& line) {
  std::lock_guard lk(g_out);
  std::cout << "replay-raw: " << line << std::endl;
}

/// Sleeps until `due` (steady clock), in steps that notice shutdown; false on shutdown.
bool sleep_until(SteadyTime due) {
  for (;;) {  // each step is at most 50 ms, and `due` is fixed: bounded
    const SteadyTime now = SteadyTime::now();
    if (now >= due) return !io::shutdown_requested();
    const int ms = static_cast<int>(std::min<int64_t>(50, (due - now).ns / 1000000 + 1));
    if (io::wait_for_shutdown(ms)) return false;
  }
}

/// Steady time at which a record recorded at `mono_ns` is due, for an anchor pair.
SteadyTime due_at(int64_t mono_ns, int64_t anchor_mono, SteadyTime anchor_now, double rate) {
  return anchor_now + Duration{static_cast<int64_t>(static_cast<double>(mono_ns - anchor_mono) / rate)};
}

bool play_udp(const Stream& s, int64_t t0, SteadyTime start, double rate, uint64_t& sent) {
  auto sock = io::UdpSocket::sender();
  if (!sock.ok()) {
    say(s.c.header.name + ": " + sock.error().to_string());
    return false;
  }
  for (const auto& r : s.c.records) {
    if (r.direction != cap::Direction::from_device) continue;
    if (!sleep_until(due_at(r.mono_ns, t0, start, rate))) return true;
    if (auto st = sock->send_to(r.bytes, s.to); !st.ok()) {
      say(s.c.header.name + ": send to " + s.to.to_string() + ": " + st.error().to_string());
      return false;
    }
    ++sent;
  }
  return true;
}

bool play_tcp(const Stream& s, double rate, double connect_timeout_s, uint64_t& sent) {
  auto l = io::TcpListener::bind(s.to);
  if (!l.ok()) {
    say(s.c.header.name + ": " + l.error().to_string());
    return false;
  }
  say(s.c.header.name + ": waiting for the client on tcp " + s.to.to_string());
  auto conn = l->accept(static_cast<int>(connect_timeout_s * 1000));
  if (!conn.ok() || conn->fd() < 0) {
    say(s.c.header.name + ": no client connected within " + std::to_string(connect_timeout_s) + " s");
    return false;
  }
  io::TcpStream& tcp = conn.value();
  uint64_t client_bytes = 0, expected = 0;
  std::vector<uint8_t> buf(65536);
  int64_t anchor_mono = s.c.records.empty() ? 0 : s.c.records.front().mono_ns;
  SteadyTime anchor_now = SteadyTime::now();
  for (const auto& r : s.c.records) {
    if (r.direction == cap::Direction::to_device) {
      // The client's request: wait (bounded) until it has sent as many bytes as recorded.
      expected += r.bytes.size();
      const SteadyTime until = SteadyTime::now() + Duration::from_seconds(10);
      while (client_bytes < expected) {
        if (SteadyTime::now() > until || io::shutdown_requested()) {
          say(s.c.header.name + ": the client sent " + std::to_string(client_bytes) + " of " +
              std::to_string(expected) + " recorded request bytes within 10 s");
          return false;
        }
        auto n = tcp.read(buf, 50);
        if (!n.ok()) {
          say(s.c.header.name + ": client: " + n.error().to_string());
          return false;
        }
        client_bytes += n.value();
      }
      anchor_mono = r.mono_ns;  // answers follow the request at their recorded delay
      anchor_now = SteadyTime::now();
      continue;
    }
    if (!sleep_until(due_at(r.mono_ns, anchor_mono, anchor_now, rate))) return true;
    if (auto st = tcp.write_all(r.bytes, 2000); !st.ok()) {
      say(s.c.header.name + ": write: " + st.error().to_string());
      return false;
    }
    ++sent;
    // What the client sends meanwhile (keepalives, the next request) counts towards the next
    // recorded request.
    if (auto n = tcp.read(buf, 0); n.ok()) client_bytes += n.value();
  }
  return true;
}

int usage(const std::string& why) {
  std::cerr << "pitsense-replay-raw: " << why
            << "\nusage: pitsense replay-raw DIR [--rate R] [--map NAME=HOST:PORT]... [--connect-timeout S]\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  io::install_shutdown_handlers();
  std::string dir;
  double rate = 1.0, connect_timeout_s = 30;
  std::map<std::string, io::Endpoint> maps;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::optional<std::string> {
      if (i + 1 >= argc) return std::nullopt;
      return std::string(argv[++i]);
    };
    if (a == "--rate" || a == "--connect-timeout") {
      auto v = value();
      char* end = nullptr;
      const double d = v ? std::strtod(v->c_str(), &end) : 0;
      if (!v || end == v->c_str() || *end != '\0' || !(d >= 0.01 && d <= 1000)) {
        return usage(a + " needs a number in [0.01, 1000]");
      }
      (a == "--rate" ? rate : connect_timeout_s) = d;
    } else if (a == "--map") {
      auto v = value();
      const size_t eq = v ? v->find('=') : std::string::npos;
      if (eq == std::string::npos) return usage("--map needs NAME=HOST:PORT");
      auto ep = io::parse_endpoint(v->substr(eq + 1));
      if (!ep.ok()) return usage("--map " + *v + ": " + ep.error().message);
      maps[v->substr(0, eq)] = ep.value();
    } else if (a == "-h" || a == "--help") {
      std::cout << "usage: pitsense replay-raw DIR [--rate R] [--map NAME=HOST:PORT]... [--connect-timeout S]\n";
      return 0;
    } else if (!a.empty() && a[0] != '-' && dir.empty()) {
      dir = a;
    } else {
      return usage("unknown argument '" + a + "'");
    }
  }
  if (dir.empty()) return usage("no capture folder given");
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return usage(dir + " is not a folder");
  std::vector<Stream> streams;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.path().extension() == ".pscap") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    auto c = io::read_capture(f.string());
    if (!c.ok()) {
      std::cerr << "pitsense-replay-raw: " << c.error().to_string() << "\n";
      return 2;
    }
    Stream s{f.string(), std::move(c.value()), {}};
    if (s.c.truncated_at) {
      say(s.file + ": cut short at byte " + std::to_string(*s.c.truncated_at) + "; playing the " +
          std::to_string(s.c.records.size()) + " complete records before it");
    }
    if (s.c.header.kind == cap::Kind::nmea_serial) {
      std::cerr << "pitsense-replay-raw: " << s.file << ": stream '" << s.c.header.name
                << "' was captured from serial device " << s.c.header.endpoint
                << "; replay-raw plays it over UDP or TCP only: give --map " << s.c.header.name
                << "=HOST:PORT and point the pose input at it\n";
      if (!maps.count(s.c.header.name)) return 2;
    }
    if (auto m = maps.find(s.c.header.name); m != maps.end()) {
      s.to = m->second;
    } else {
      auto ep = io::parse_endpoint(s.c.header.endpoint);
      if (!ep.ok()) {
        std::cerr << "pitsense-replay-raw: " << s.file << ": endpoint '" << s.c.header.endpoint
                  << "': " << ep.error().message << "\n";
        return 2;
      }
      s.to = ep.value();
    }
    streams.push_back(std::move(s));
  }
  if (streams.empty()) return usage(dir + " holds no .pscap files");
  // One clock for the datagram streams, from the earliest record of any of them.
  int64_t t0 = INT64_MAX;
  for (const auto& s : streams) {
    if (!s.c.records.empty()) t0 = std::min(t0, s.c.records.front().mono_ns);
  }
  const SteadyTime start = SteadyTime::now();
  std::vector<std::thread> threads;
  std::vector<uint64_t> sent(streams.size(), 0);
  std::atomic<int> failed{0};
  for (size_t i = 0; i < streams.size(); ++i) {
    const Stream& s = streams[i];
    say(s.c.header.name + " (" + std::string(cap::to_string(s.c.header.kind)) + ", " +
        std::to_string(s.c.records.size()) + " records) -> " + s.to.to_string());
    threads.emplace_back([&, i] {
      const bool udp = s.c.header.kind == cap::Kind::sync_udp || s.c.header.kind == cap::Kind::nmea_udp ||
                       s.c.header.kind == cap::Kind::nmea_serial;
      const bool ok = udp ? play_udp(streams[i], t0, start, rate, sent[i])
                          : play_tcp(streams[i], rate, connect_timeout_s, sent[i]);
      if (!ok) ++failed;
    });
  }
  for (auto& t : threads) t.join();
  for (size_t i = 0; i < streams.size(); ++i) {
    say(streams[i].c.header.name + ": sent " + std::to_string(sent[i]) + " record(s)");
  }
  return failed > 0 ? 1 : 0;
}
