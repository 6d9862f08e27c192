#include "ws_server.hpp"

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <iostream>
#include <optional>
#include <set>

namespace pitsense::gateway {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = net::ip::tcp;

namespace {
std::chrono::steady_clock::duration seconds(double s) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(s));
}
constexpr size_t kMaxPendingBroadcasts = 64;  // posted to the network thread, not yet run
}  // namespace

class WsSession;

struct WsServer::Impl {
  explicit Impl(ServerOptions o) : opt(std::move(o)) {}
  ServerOptions opt;
  net::io_context ioc{1};
  tcp::acceptor acceptor{ioc};
  std::vector<ws::Channel> channels;
  std::vector<uint32_t> channel_ids;
  std::string server_info, advertise;
  std::set<std::shared_ptr<WsSession>> sessions;  // network thread only
  // The last message of every channel (network thread only): a new subscriber gets it at
  // once, as a DDS late joiner gets a transient-local sample (a sweep cloud comes every few s).
  std::map<uint32_t, std::pair<uint64_t, std::shared_ptr<const std::string>>> latest;
  std::atomic<size_t> pending_broadcasts{0};
  std::atomic<uint64_t> broadcasts_dropped{0};
  mutable std::mutex mu;  // n
  ServerCounters n;

  void count(uint64_t ServerCounters::*field, uint64_t k = 1) {
    std::lock_guard<std::mutex> lock(mu);
    n.*field += k;
  }
  void do_accept();
};

class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(WsServer::Impl* srv, beast::tcp_stream&& stream)
      : srv_(srv), ws_(std::move(stream)), q_(srv->opt.queue) {}

  void start(http::request<http::string_body> req) {
    beast::get_lowest_layer(ws_).expires_never();
    websocket::stream_base::timeout t{};
    t.handshake_timeout = seconds(srv_->opt.handshake_timeout_s);
    t.idle_timeout = seconds(srv_->opt.idle_timeout_s);
    t.keep_alive_pings = true;
    ws_.set_option(t);
    const std::string offered(req[http::field::sec_websocket_protocol]);
    const bool ours = offered.find(ws::kSubprotocol) != std::string::npos;
    const std::string name = srv_->opt.name;
    ws_.set_option(websocket::stream_base::decorator([ours, name](websocket::response_type& res) {
      res.set(http::field::server, name);
      if (ours) res.set(http::field::sec_websocket_protocol, std::string(ws::kSubprotocol));
    }));
    ws_.read_message_max(srv_->opt.max_client_message_bytes);
    ws_.async_accept(req,
                     [self = shared_from_this()](beast::error_code ec) { self->on_accept(ec); });
  }

  void deliver(uint32_t channel_id, uint64_t ts,
               const std::shared_ptr<const std::string>& payload) {
    for (uint32_t sub : subs_.for_channel(channel_id)) deliver_one(sub, channel_id, ts, payload);
  }

  void deliver_one(uint32_t sub, uint32_t channel_id, uint64_t ts,
                   const std::shared_ptr<const std::string>& payload) {
    {
      OutMessage m;
      const auto h = ws::encode_message_data_header(sub, ts);
      m.head.assign(reinterpret_cast<const char*>(h.data()), h.size());
      m.payload = payload;
      m.binary = true;
      m.channel_id = channel_id;
      enqueue(std::move(m));
    }
  }

  /// Hard close: cancels every pending operation; their handlers end the session.
  void drop() {
    beast::error_code ec;
    beast::get_lowest_layer(ws_).socket().shutdown(tcp::socket::shutdown_both, ec);
    beast::get_lowest_layer(ws_).close();
  }

 private:
  void on_accept(beast::error_code ec) {
    if (ec) {
      srv_->count(ec == beast::error::timeout ? &ServerCounters::rejected_handshake_timeout
                                              : &ServerCounters::rejected_garbage);
      return;
    }
    if (srv_->acceptor.is_open() == false) return;  // stopping
    open_ = true;
    srv_->sessions.insert(shared_from_this());
    {
      std::lock_guard<std::mutex> lock(srv_->mu);
      ++srv_->n.clients_accepted;
      srv_->n.clients_connected = srv_->sessions.size();
    }
    enqueue_control(srv_->server_info);
    enqueue_control(srv_->advertise);
    do_read();
  }

  void do_read() {
    ws_.async_read(
        rbuf_, [self = shared_from_this()](beast::error_code ec, size_t) { self->on_read(ec); });
  }

  void on_read(beast::error_code ec) {
    if (ec) {
      if (ec == websocket::error::message_too_big) {
        srv_->count(&ServerCounters::rejected_oversize);
        std::cerr << "pitsense-gateway: client sent a frame over "
                  << srv_->opt.max_client_message_bytes << " bytes: disconnected" << std::endl;
      } else if (ec == beast::error::timeout) {
        srv_->count(&ServerCounters::rejected_idle_timeout);
      }
      finish();
      return;
    }
    if (!ws_.got_text()) {
      reject_garbage("binary frame (this server offers no clientPublish)");
      return;
    }
    const std::string text = beast::buffers_to_string(rbuf_.data());
    rbuf_.consume(rbuf_.size());
    auto m = ws::decode_client_text(text);
    if (!m.ok()) {
      reject_garbage(m.error().code + ": " + m.error().message);
      return;
    }
    std::vector<std::string> warnings;
    if (auto* s = std::get_if<ws::Subscribe>(&m.value())) {
      std::vector<uint32_t> added;
      for (const auto& [id, ch] : s->subscriptions) {
        if (!subs_.channel_of(id)) added.push_back(id);
      }
      warnings = subs_.apply(*s, srv_->channel_ids);
      for (uint32_t id : added) {
        const auto ch = subs_.channel_of(id);
        if (!ch) continue;
        auto it = srv_->latest.find(*ch);
        if (it != srv_->latest.end()) deliver_one(id, *ch, it->second.first, it->second.second);
      }
    } else if (auto* u = std::get_if<ws::Unsubscribe>(&m.value())) {
      warnings = subs_.apply(*u);
    } else {
      warnings.push_back("op '" + std::get<ws::Unsupported>(m.value()).op +
                         "' is not supported by this server");
    }
    for (const auto& w : warnings) {
      srv_->count(&ServerCounters::status_warnings_sent);
      enqueue_control(ws::encode_status(ws::StatusLevel::kWarning, w));
    }
    if (open_) do_read();
  }

  void reject_garbage(const std::string& why) {
    srv_->count(&ServerCounters::rejected_garbage);
    std::cerr << "pitsense-gateway: client sent garbage (" << why.substr(0, 200)
              << "): disconnected" << std::endl;
    drop();
    finish();
  }

  void enqueue_control(std::string text) {
    OutMessage m;
    m.head = std::move(text);
    m.control = true;
    enqueue(std::move(m));
  }

  void enqueue(OutMessage m) {
    if (!open_) return;
    const PushResult r = q_.push(std::move(m));
    if (r.dropped > 0) {
      std::lock_guard<std::mutex> lock(srv_->mu);
      srv_->n.messages_dropped += r.dropped;
      srv_->n.bytes_dropped += r.dropped_bytes;
    }
    if (r.overflow) {
      srv_->count(&ServerCounters::rejected_queue_overflow);
      drop();
      finish();
      return;
    }
    flush();
  }

  void flush() {
    if (writing_ || q_.empty() || !open_) return;
    current_ = q_.pop();
    writing_ = true;
    ws_.binary(current_.binary);
    std::array<net::const_buffer, 2> bufs = {
        net::buffer(current_.head),
        current_.payload ? net::buffer(*current_.payload) : net::const_buffer()};
    ws_.async_write(bufs, [self = shared_from_this()](beast::error_code ec, size_t bytes) {
      self->on_write(ec, bytes);
    });
  }

  void on_write(beast::error_code ec, size_t bytes) {
    writing_ = false;
    current_ = {};
    if (ec) {
      finish();
      return;
    }
    {
      std::lock_guard<std::mutex> lock(srv_->mu);
      ++srv_->n.messages_sent;
      srv_->n.bytes_sent += bytes;
    }
    flush();
  }

  void finish() {
    if (!open_) return;
    open_ = false;
    drop();
    auto self = shared_from_this();
    srv_->sessions.erase(self);
    std::lock_guard<std::mutex> lock(srv_->mu);
    srv_->n.clients_connected = srv_->sessions.size();
  }

  WsServer::Impl* srv_;
  websocket::stream<beast::tcp_stream> ws_;
  beast::flat_buffer rbuf_;
  SendQueue q_;
  ws::Subscriptions subs_;
  OutMessage current_;
  bool writing_ = false;
  bool open_ = false;
};

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(WsServer::Impl* srv, tcp::socket&& s) : srv_(srv), stream_(std::move(s)) {}

  void run() {
    stream_.expires_after(seconds(srv_->opt.handshake_timeout_s));
    parser_.emplace();
    parser_->header_limit(8192);
    parser_->body_limit(4096);
    http::async_read(
        stream_, buf_, *parser_,
        [self = shared_from_this()](beast::error_code ec, size_t) { self->on_read(ec); });
  }

 private:
  void on_read(beast::error_code ec) {
    if (ec) {
      if (ec == beast::error::timeout) {
        srv_->count(&ServerCounters::rejected_handshake_timeout);
      } else if (ec != http::error::end_of_stream || buf_.size() > 0) {
        srv_->count(&ServerCounters::rejected_garbage);
      }
      close();
      return;
    }
    auto req = parser_->release();
    if (websocket::is_upgrade(req)) {
      if (srv_->sessions.size() >= srv_->opt.max_clients) {
        srv_->count(&ServerCounters::rejected_too_many_clients);
        respond(http::status::service_unavailable, "text/plain", "too many clients\n", req);
        return;
      }
      std::make_shared<WsSession>(srv_, std::move(stream_))->start(std::move(req));
      return;
    }
    const auto target = req.target();
    if ((req.method() == http::verb::get || req.method() == http::verb::head) &&
        (target == "/" || target == "/index.html")) {
      srv_->count(&ServerCounters::http_pages_served);
      respond(http::status::ok, "text/html; charset=utf-8", srv_->opt.index_html, req);
    } else {
      srv_->count(&ServerCounters::http_not_found);
      respond(http::status::not_found, "text/plain", "not found\n", req);
    }
  }

  void respond(http::status status, const char* type, const std::string& body,
               const http::request<http::string_body>& req) {
    res_.emplace(status, req.version());
    res_->set(http::field::server, srv_->opt.name);
    res_->set(http::field::content_type, type);
    res_->set(http::field::cache_control, "no-store");
    res_->keep_alive(false);
    if (req.method() != http::verb::head) res_->body() = body;
    res_->prepare_payload();
    http::async_write(stream_, *res_,
                      [self = shared_from_this()](beast::error_code, size_t) { self->close(); });
  }

  void close() {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_both, ec);
    stream_.close();
  }

  WsServer::Impl* srv_;
  beast::tcp_stream stream_;
  beast::flat_buffer buf_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::optional<http::response<http::string_body>> res_;
};

void WsServer::Impl::do_accept() {
  acceptor.async_accept(net::make_strand(ioc), [this](beast::error_code ec, tcp::socket s) {
    if (ec) {
      if (!acceptor.is_open()) return;
    } else {
      std::make_shared<HttpSession>(this, std::move(s))->run();
    }
    do_accept();
  });
}

WsServer::WsServer(ServerOptions options) : impl_(std::make_shared<Impl>(std::move(options))) {}

WsServer::~WsServer() { stop(); }

Result<uint16_t> WsServer::start(std::vector<ws::Channel> channels) {
  auto& s = *impl_;
  s.channels = std::move(channels);
  for (const auto& c : s.channels) s.channel_ids.push_back(c.id);
  s.server_info = ws::encode_server_info(
      s.opt.name, {}, {{"pitsense", "gateway"}},
      std::to_string(std::chrono::system_clock::now().time_since_epoch().count()));
  s.advertise = ws::encode_advertise(s.channels);
  beast::error_code ec;
  const auto addr = net::ip::make_address(s.opt.address, ec);
  if (ec) return make_error("bad_address", "'" + s.opt.address + "': " + ec.message());
  const tcp::endpoint ep(addr, s.opt.port);
  s.acceptor.open(ep.protocol(), ec);
  if (!ec) s.acceptor.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) s.acceptor.bind(ep, ec);
  if (!ec) s.acceptor.listen(net::socket_base::max_listen_connections, ec);
  if (ec) {
    return make_error("bind_failed",
                      s.opt.address + ":" + std::to_string(s.opt.port) + ": " + ec.message());
  }
  const uint16_t port = s.acceptor.local_endpoint().port();
  s.do_accept();
  thread_ = std::thread([impl = impl_] { impl->ioc.run(); });
  return port;
}

void WsServer::stop() {
  if (!thread_.joinable()) return;
  net::post(impl_->ioc, [impl = impl_.get()] {
    beast::error_code ec;
    impl->acceptor.close(ec);
    auto sessions = impl->sessions;
    for (const auto& s : sessions) s->drop();
    impl->sessions.clear();
  });
  net::post(impl_->ioc, [impl = impl_.get()] { impl->ioc.stop(); });
  thread_.join();
}

void WsServer::broadcast(uint32_t channel_id, uint64_t timestamp_ns,
                         std::shared_ptr<const std::string> payload) {
  Impl* impl = impl_.get();
  if (impl->pending_broadcasts.fetch_add(1) >= kMaxPendingBroadcasts) {
    impl->pending_broadcasts.fetch_sub(1);
    impl->broadcasts_dropped.fetch_add(1);
    return;
  }
  net::post(impl->ioc, [impl, channel_id, timestamp_ns, payload = std::move(payload)] {
    impl->pending_broadcasts.fetch_sub(1);
    impl->count(&ServerCounters::broadcasts);
    impl->latest[channel_id] = {timestamp_ns, payload};
    auto sessions = impl->sessions;  // a delivery may end a session
    for (const auto& s : sessions) s->deliver(channel_id, timestamp_ns, payload);
  });
}

ServerCounters WsServer::counters() const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  ServerCounters c = impl_->n;
  c.broadcasts_dropped = impl_->broadcasts_dropped.load();
  return c;
}

}  // namespace pitsense::gateway
