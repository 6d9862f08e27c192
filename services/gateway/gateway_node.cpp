#include "gateway_node.hpp"

#include <chrono>
#include <iostream>

#include "pitsense/gateway/base64.hpp"
#include "pitsense/gateway/foxglove.hpp"
#include "pitsense/io/signals.hpp"
#include "pitsense/io/socket.hpp"
#include "web_page.hpp"

namespace pitsense::gateway {

namespace {

UtcTime utc_now() {
  return UtcTime{std::chrono::duration_cast<std::chrono::nanoseconds>(
                     std::chrono::system_clock::now().time_since_epoch())
                     .count()};
}

struct KindInfo {
  const char* name;
  ChannelKind kind;
  SchemaId schema;
};
constexpr KindInfo kKinds[] = {
    {"cloud", ChannelKind::kCloud, SchemaId::kPointCloud},
    {"pose", ChannelKind::kPose, SchemaId::kPoseInFrame},
    {"transform", ChannelKind::kTransform, SchemaId::kFrameTransforms},
    {"fix", ChannelKind::kFix, SchemaId::kLocationFix},
    {"scan", ChannelKind::kScan, SchemaId::kLaserScan},
    {"diagnostics", ChannelKind::kDiagnostics, SchemaId::kStatus},
    {"time_status", ChannelKind::kTimeStatus, SchemaId::kStatus},
};
const KindInfo& info(ChannelKind k) {
  for (const auto& i : kKinds) {
    if (i.kind == k) return i;
  }
  return kKinds[0];
}

}  // namespace

Result<NodeConfig> parse_config(const config::Document& doc) {
  config::Reader r(doc);
  config::Node root = r.root();
  NodeConfig c;
  {
    const std::string bind = root.get<std::string>("bind");
    auto ep = io::parse_endpoint(bind);
    if (!ep.ok()) {
      if (!bind.empty()) root.error("bind", ep.error().message);
    } else {
      c.server.address = ep->host;
      c.server.port = ep->port;
    }
  }
  {
    config::Node cl = root.child("client");
    c.server.queue.max_bytes =
        static_cast<size_t>(cl.get<double>("queue_max_bytes", {1 << 16, 1 << 30}));
    c.server.queue.max_messages =
        static_cast<size_t>(cl.get<int>("queue_max_messages", {1, 100000}));
    c.server.queue.large_bytes =
        static_cast<size_t>(cl.get<double>("large_message_bytes", {1, 1 << 30}));
    c.server.queue.max_control = static_cast<size_t>(cl.get<int>("queue_max_control", {4, 100000}));
    c.server.max_client_message_bytes =
        static_cast<size_t>(cl.get<double>("max_message_bytes", {256, 1 << 24}));
    c.server.handshake_timeout_s = cl.get<double>("handshake_timeout_s", {0.1, 600});
    c.server.idle_timeout_s = cl.get<double>("idle_timeout_s", {0.5, 3600});
    c.server.max_clients = static_cast<size_t>(cl.get<int>("max_clients", {1, 10000}));
    cl.finish();
  }
  // Fleet: `machines: [a, b]` serves every channel once per machine, from that machine's topics
  // (/a/pitsense/...) and advertised under its name (/a + as).
  std::vector<bus::Names> machines;
  if (root.has("machines")) {
    std::string list;
    for (const auto& m : root.get_string_list("machines")) list += (list.empty() ? "" : ",") + m;
    auto m = bus::parse_machine_list(list, "machines");
    if (m.ok()) {
      machines = std::move(m.value());
    } else {
      root.error("machines", m.error().message);
    }
  }
  c.diagnostics_period_s = root.get<double>("diagnostics_period_s", {0.05, 3600});
  auto chans = root.children("channels");
  std::vector<std::string> names;
  for (const auto& k : kKinds) names.emplace_back(k.name);
  for (size_t i = 0; i < chans.size(); ++i) {
    auto& n = chans[i];
    ChannelConfig ch;
    ch.topic = n.get<std::string>("topic");
    if (!ch.topic.empty() && ch.topic[0] != '/')
      n.error("topic", "must be an absolute ROS topic name ('/...')");
    const std::string kind = n.get_enum("type", names);
    for (const auto& k : kKinds) {
      if (kind == k.name) ch.kind = k.kind;
    }
    ch.as = n.get_optional<std::string>("as").value_or(ch.topic);
    if (!ch.as.empty() && ch.as[0] != '/') n.error("as", "must be an absolute topic name ('/...')");
    ch.voxel_m = n.get_optional<double>("voxel_m", {0, 100}).value_or(0);
    if (ch.voxel_m > 0 && ch.kind != ChannelKind::kCloud) n.error("voxel_m", "only for type cloud");
    for (const auto& prev : c.channels) {
      if (prev.as == ch.as) n.error("as", "channel '" + ch.as + "' is advertised twice");
    }
    n.finish();
    c.channels.push_back(ch);
  }
  if (chans.empty() && root.has("channels"))
    root.error("channels", "must list at least one channel");
  if (!machines.empty()) {
    std::vector<ChannelConfig> fleet;
    for (const auto& m : machines) {
      for (ChannelConfig ch : c.channels) {
        ch.topic = m.qualify(ch.topic);
        ch.as = "/" + m.machine() + ch.as;
        ch.machine = m.machine();
        fleet.push_back(std::move(ch));
      }
    }
    c.channels = std::move(fleet);
  }
  root.finish();
  if (!r.ok()) return r.as_error();
  return c;
}

Result<NodeConfig> load_config(const std::string& file) {
  auto doc = config::load_file(file);
  if (!doc.ok()) return doc.error();
  return parse_config(doc.value());
}

GatewayNode::GatewayNode(NodeConfig cfg, std::shared_ptr<bus::Participant> bus)
    : cfg_(std::move(cfg)), bus_(std::move(bus)), server_([&] {
        ServerOptions o = cfg_.server;
        o.index_html = std::string(kIndexHtml);
        return o;
      }()) {
  slots_.resize(cfg_.channels.size());
}

GatewayNode::~GatewayNode() {
  subs_.clear();
  server_.stop();
}

template <class T>
Status GatewayNode::subscribe(size_t index, const bus::Qos& qos) {
  auto s = bus_->subscribe<T>(cfg_.channels[index].topic, qos,
                              [this, index](const T& m) { on_message(index, &m); });
  if (!s.ok()) return s.error();
  subs_.push_back(std::move(s).value());
  return Ok{};
}

Status GatewayNode::start() {
  // A channel of no listed machine reads this host's own topics (PITSENSE_MACHINE).
  const bus::Names own = bus_->names();
  for (auto& ch : cfg_.channels) {
    if (ch.machine.empty()) ch.topic = own.qualify(ch.topic);
  }
  std::vector<ws::Channel> channels;
  for (size_t i = 0; i < cfg_.channels.size(); ++i) {
    const Schema s = schema(info(cfg_.channels[i].kind).schema);
    ws::Channel c;
    c.id = static_cast<uint32_t>(i + 1);
    c.topic = cfg_.channels[i].as;
    c.schema_name = s.name;
    c.schema = base64_encode(s.descriptor_set);
    channels.push_back(std::move(c));
  }
  auto port = server_.start(std::move(channels));
  if (!port.ok()) return port.error();
  port_ = port.value();
  std::cout << "pitsense-gateway: serving http://" << cfg_.server.address << ":" << port_
            << "/ and ws://" << cfg_.server.address << ":" << port_ << " (foxglove.websocket.v1)"
            << std::endl;
  auto dp = bus_->advertise<msg::DiagnosticArray>(own.topic(bus::Topic::kDiagnostics),
                                                  bus::topic_spec(bus::Topic::kDiagnostics).qos);
  if (!dp.ok()) return dp.error();
  diag_pub_ = std::move(dp).value();
  for (size_t i = 0; i < cfg_.channels.size(); ++i) {
    Status s = Ok{};
    switch (cfg_.channels[i].kind) {
      case ChannelKind::kCloud:
        s = subscribe<msg::PointCloud2>(i, bus::qos::cloud());
        break;
      case ChannelKind::kPose:
      case ChannelKind::kTransform:
        s = subscribe<msg::Odometry>(i, bus::qos::stream(200));
        break;
      case ChannelKind::kFix:
        s = subscribe<msg::NavSatFix>(i, bus::qos::stream(50));
        break;
      case ChannelKind::kScan:
        s = subscribe<msg::LaserScan>(i, bus::qos::sensor());
        break;
      case ChannelKind::kDiagnostics:
        s = subscribe<msg::DiagnosticArray>(i, bus::qos::stream(50));
        break;
      case ChannelKind::kTimeStatus:
        s = subscribe<msg::TimeSyncStatus>(i, bus::qos::state());
        break;
    }
    if (!s.ok()) return s;
  }
  return Ok{};
}

void GatewayNode::send(size_t index, UtcTime stamp, std::string bytes) {
  server_.broadcast(static_cast<uint32_t>(index + 1),
                    static_cast<uint64_t>(std::max<int64_t>(0, stamp.ns)),
                    std::make_shared<const std::string>(std::move(bytes)));
  std::lock_guard<std::mutex> lock(mu_);
  ++slots_[index].n.sent;
}

void GatewayNode::on_message(size_t index, const void* sample) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    ++slots_[index].n.received;
  }
  switch (cfg_.channels[index].kind) {
    case ChannelKind::kCloud: {
      std::lock_guard<std::mutex> lock(mu_);
      if (slots_[index].pending) ++slots_[index].n.superseded;
      slots_[index].pending = *static_cast<const msg::PointCloud2*>(sample);
      cv_.notify_one();
      return;
    }
    case ChannelKind::kPose: {
      const auto& o = *static_cast<const msg::Odometry*>(sample);
      send(index, o.header.stamp, encode_pose_in_frame(o));
      return;
    }
    case ChannelKind::kTransform: {
      const auto& o = *static_cast<const msg::Odometry*>(sample);
      send(index, o.header.stamp, encode_frame_transforms(o));
      return;
    }
    case ChannelKind::kFix: {
      const auto& f = *static_cast<const msg::NavSatFix*>(sample);
      send(index, f.header.stamp, encode_location_fix(f));
      return;
    }
    case ChannelKind::kScan: {
      const auto& s = *static_cast<const msg::LaserScan*>(sample);
      send(index, s.header.stamp, encode_laser_scan(s));
      return;
    }
    case ChannelKind::kDiagnostics: {
      const auto& d = *static_cast<const msg::DiagnosticArray*>(sample);
      for (auto& b : encode_status(d)) send(index, d.header.stamp, std::move(b));
      return;
    }
    case ChannelKind::kTimeStatus: {
      const auto& t = *static_cast<const msg::TimeSyncStatus*>(sample);
      send(index, t.header.stamp, encode_status(t));
      return;
    }
  }
}

std::vector<ChannelCounters> GatewayNode::channel_counters() {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<ChannelCounters> out;
  for (const auto& s : slots_) out.push_back(s.n);
  return out;
}

msg::DiagnosticArray GatewayNode::diagnostics(UtcTime stamp) {
  const ServerCounters n = server_.counters();
  const auto ch = channel_counters();
  msg::DiagnosticArray a;
  a.header.stamp = stamp;
  msg::DiagnosticStatus s;
  s.name = "pitsense-gateway";
  s.hardware_id = "gateway";
  uint64_t rejected = 0;
  for (const auto& c : ch) rejected += c.rejected;
  const uint64_t bad_clients = n.rejected_garbage + n.rejected_oversize +
                               n.rejected_handshake_timeout + n.rejected_idle_timeout +
                               n.rejected_queue_overflow + n.rejected_too_many_clients;
  const bool trouble = rejected + bad_clients + n.messages_dropped + n.broadcasts_dropped > 0;
  s.level = trouble ? msg::DiagnosticStatus::kWarn : msg::DiagnosticStatus::kOk;
  s.message = trouble ? "messages rejected or dropped, or clients disconnected (see values)" : "ok";
  auto kv = [&](const std::string& k, uint64_t v) { s.values.push_back({k, std::to_string(v)}); };
  s.values.push_back({"bind", cfg_.server.address + ":" + std::to_string(port_)});
  kv("clients_connected", n.clients_connected);
  kv("clients_accepted", n.clients_accepted);
  kv("http_pages_served", n.http_pages_served);
  kv("http_not_found", n.http_not_found);
  kv("clients_rejected_garbage", n.rejected_garbage);
  kv("clients_rejected_oversize", n.rejected_oversize);
  kv("clients_rejected_handshake_timeout", n.rejected_handshake_timeout);
  kv("clients_rejected_idle_timeout", n.rejected_idle_timeout);
  kv("clients_rejected_queue_overflow", n.rejected_queue_overflow);
  kv("clients_rejected_too_many", n.rejected_too_many_clients);
  kv("messages_sent", n.messages_sent);
  kv("bytes_sent", n.bytes_sent);
  kv("messages_dropped_slow_client", n.messages_dropped);
  kv("bytes_dropped_slow_client", n.bytes_dropped);
  kv("broadcasts_dropped", n.broadcasts_dropped);
  kv("status_warnings_sent", n.status_warnings_sent);
  for (size_t i = 0; i < ch.size(); ++i) {
    const std::string p = "channel " + cfg_.channels[i].as + " ";
    kv(p + "received", ch[i].received);
    kv(p + "sent", ch[i].sent);
    kv(p + "rejected", ch[i].rejected);
    if (cfg_.channels[i].kind == ChannelKind::kCloud) {
      kv(p + "superseded", ch[i].superseded);
      kv(p + "points_in", ch[i].points_in);
      kv(p + "points_out", ch[i].points_out);
    }
    if (!ch[i].last_error.empty()) s.values.push_back({p + "last_error", ch[i].last_error});
  }
  a.status.push_back(std::move(s));
  return a;
}

void GatewayNode::publish_diagnostics() { (void)diag_pub_->publish(diagnostics(utc_now())); }

void GatewayNode::run() {
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(cfg_.diagnostics_period_s));
  auto next_diag = std::chrono::steady_clock::now() + period;
  while (!io::shutdown_requested()) {
    std::optional<size_t> index;
    std::optional<msg::PointCloud2> job;
    {
      std::unique_lock<std::mutex> lock(mu_);
      cv_.wait_for(lock, std::chrono::milliseconds(100), [&] {
        for (const auto& s : slots_) {
          if (s.pending) return true;
        }
        return false;
      });
      for (size_t i = 0; i < slots_.size(); ++i) {
        if (slots_[i].pending) {
          index = i;
          job = std::move(slots_[i].pending);
          slots_[i].pending.reset();
          break;
        }
      }
    }
    if (job) {
      auto enc = encode_point_cloud(*job, cfg_.channels[*index].voxel_m);
      if (!enc.ok()) {
        std::lock_guard<std::mutex> lock(mu_);
        ++slots_[*index].n.rejected;
        slots_[*index].n.last_error = enc.error().to_string();
        std::cerr << "pitsense-gateway: " << cfg_.channels[*index].topic
                  << ": cloud rejected: " << enc.error().to_string() << std::endl;
      } else {
        {
          std::lock_guard<std::mutex> lock(mu_);
          slots_[*index].n.points_in += enc->points_in;
          slots_[*index].n.points_out += enc->points_out;
        }
        send(*index, job->header.stamp, std::move(enc->bytes));
      }
    }
    if (std::chrono::steady_clock::now() >= next_diag) {
      publish_diagnostics();
      next_diag = std::chrono::steady_clock::now() + period;
    }
  }
  subs_.clear();  // no more callbacks
  publish_diagnostics();
  server_.stop();
}

}  // namespace pitsense::gateway
