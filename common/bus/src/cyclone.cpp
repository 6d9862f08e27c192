// OVERVIEW
// Cyclone DDS backend (C API, types from idlc). Conversions domain <-> generated C structs
// are here and nowhere else. Writes borrow the domain sample's buffers (no copy: strings and
// primitive sequences point into the domain object; struct sequences use a per-write arena).
// Reads take loans and convert into a domain object on the subscription's own thread
// (one thread + waitset per subscription).
#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>
#include <dds/ddsi/q_protocol.h>
#include <netdb.h>
#include <sys/socket.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include "builtin_interfaces/msg/Time.h"
#include "diagnostic_msgs/msg/DiagnosticArray.h"
#include "geometry_msgs/msg/PoseWithCovarianceStamped.h"
#include "geometry_msgs/msg/TransformStamped.h"
#include "internal.hpp"
#include "walk.hpp"
#include "nav_msgs/msg/Odometry.h"
#include "pitsense_msgs/msg/ScanFrame.h"
#include "pitsense_msgs/msg/TimeSyncStatus.h"
#include "sensor_msgs/msg/Imu.h"
#include "sensor_msgs/msg/LaserScan.h"
#include "sensor_msgs/msg/NavSatFix.h"
#include "sensor_msgs/msg/PointCloud2.h"
#include "tf2_msgs/msg/TFMessage.h"

namespace pitsense::bus::internal {
namespace {

// ---------------------------------------------------------------------------------------------
// Conversions
// ---------------------------------------------------------------------------------------------

#define C_(pkg, name) pkg##_msg_dds__##name##_

/// A Cyclone sequence type (dds_sequence_*): {_maximum, _length, _buffer, _release}.
template <class S>
concept CySequence = requires(S s) {
  s._buffer;
  s._length;
  s._release;
};

/// Domain -> idlc C struct. Strings and primitive sequences point into the domain object (no
/// copy; the C struct lives only for one dds_write); arrays of structs come from the arena.
class ToC {
 public:
  template <class A>
    requires std::is_arithmetic_v<A>
  void copy(const A& d, A& c) { c = d; }
  void copy(const UtcTime& d, C_(builtin_interfaces, Time)& c) {
    const auto t = to_ros_time(d);
    c.sec = t.sec;
    c.nanosec = t.nanosec;
  }
  void copy(const std::string& d, char*& c) { c = const_cast<char*>(d.c_str()); }
  template <class E, size_t N>
  void copy(const std::array<E, N>& d, E (&c)[N]) { std::memcpy(c, d.data(), sizeof(c)); }
  template <class E, CySequence S>
  void copy(const std::vector<E>& d, S& c) {
    using CE = std::remove_pointer_t<decltype(c._buffer)>;
    c._maximum = c._length = static_cast<uint32_t>(d.size());
    c._release = false;
    if constexpr (std::is_same_v<E, CE>) {
      c._buffer = d.empty() ? nullptr : const_cast<E*>(d.data());
    } else {
      c._buffer = nullptr;
      if (d.empty()) return;
      blocks_.push_back(std::make_unique<std::byte[]>(d.size() * sizeof(CE)));  // zeroed
      c._buffer = reinterpret_cast<CE*>(blocks_.back().get());
      for (size_t i = 0; i < d.size(); ++i) copy_fields(*this, d[i], c._buffer[i]);
    }
  }

 private:
  std::vector<std::unique_ptr<std::byte[]>> blocks_;
};

/// idlc C struct (a loaned or read sample) -> domain.
struct FromC {
  template <class A>
    requires std::is_arithmetic_v<A>
  void copy(const A& c, A& d) { d = c; }
  void copy(const C_(builtin_interfaces, Time)& c, UtcTime& d) {
    d = from_ros_time(c.sec, c.nanosec);
  }
  void copy(const char* c, std::string& d) { d = c != nullptr ? std::string(c) : std::string(); }
  template <class E, size_t N>
  void copy(const E (&c)[N], std::array<E, N>& d) { std::memcpy(d.data(), c, sizeof(c)); }
  template <CySequence S, class E>
  void copy(const S& c, std::vector<E>& d) {
    const uint32_t n = c._buffer != nullptr ? c._length : 0;
    if constexpr (std::is_same_v<E, std::remove_cv_t<std::remove_pointer_t<decltype(c._buffer)>>>) {
      d.assign(c._buffer, c._buffer + n);
    } else {
      d.resize(n);
      for (uint32_t i = 0; i < n; ++i) copy_fields(*this, c._buffer[i], d[i]);
    }
  }
};

template <class D>
struct Cy;
#define CY_TYPE(D, pkg, name)                                                     \
  template <>                                                                     \
  struct Cy<msg::D> {                                                             \
    using C = C_(pkg, name);                                                      \
    static const dds_topic_descriptor_t* desc() { return &pkg##_msg_dds__##name##__desc; } \
  };
PITSENSE_BUS_TYPES(CY_TYPE)
#undef CY_TYPE

const dds_topic_descriptor_t* descriptor(TypeId id) {
  return with_type(id, [](auto tag) { return Cy<typename decltype(tag)::type>::desc(); });
}

std::string rc_text(dds_return_t rc) { return std::string(dds_strretcode(rc)); }

// ---------------------------------------------------------------------------------------------
// Configuration
// ---------------------------------------------------------------------------------------------

// Default: loopback only, unicast discovery to 127.0.0.1 (participant indices 0..31, the same
// RTPS port mapping Fast DDS uses), large-sample friendly. A user XML replaces it.
constexpr const char* kDefaultConfig = R"(<CycloneDDS><Domain id="any">
  <General>
    <Interfaces><NetworkInterface address="127.0.0.1" multicast="false"/></Interfaces>
    <AllowMulticast>false</AllowMulticast>
    <MaxMessageSize>65000B</MaxMessageSize>
    <FragmentSize>60000B</FragmentSize>
  </General>
  <Discovery>
    <ParticipantIndex>auto</ParticipantIndex>
    <MaxAutoParticipantIndex>31</MaxAutoParticipantIndex>
    <Peers><Peer address="127.0.0.1"/></Peers>
  </Discovery>
  <Internal>
    <SocketReceiveBufferSize min="default" max="4MiB"/>
    <SocketSendBufferSize min="64KiB" max="4MiB"/>
    <GenerateKeyhash>true</GenerateKeyhash>
    <Watermarks><WhcHigh>32MB</WhcHigh></Watermarks>
  </Internal>
</Domain></CycloneDDS>)";

/// The host part of every <Peer address="..."/> of a Cyclone XML text (comments skipped):
/// "udp/" or "tcp/" prefixes and a ":port" suffix removed, "[v6]" brackets taken off.
/// Addresses that use Cyclone's ${VAR} expansion are left out (known only to Cyclone).
std::vector<std::string> peer_hosts(std::string text) {
  for (size_t a = text.find("<!--"); a != std::string::npos; a = text.find("<!--", a)) {
    const size_t b = text.find("-->", a);
    text.erase(a, b == std::string::npos ? std::string::npos : b + 3 - a);
  }
  std::vector<std::string> hosts;
  for (size_t at = text.find("<Peer"); at != std::string::npos; at = text.find("<Peer", at + 5)) {
    const char next = at + 5 < text.size() ? text[at + 5] : '>';
    if (next != ' ' && next != '\t' && next != '\n' && next != '\r' && next != '/') continue;  // <Peers>
    const size_t end = text.find('>', at);
    const std::string tag = text.substr(at, end == std::string::npos ? std::string::npos : end - at);
    const size_t q = tag.find("address=\"");
    if (q == std::string::npos) continue;
    const size_t v = q + 9, ve = tag.find('"', v);
    std::string h = tag.substr(v, ve == std::string::npos ? std::string::npos : ve - v);
    if (h.find('$') != std::string::npos) continue;
    if (h.rfind("udp/", 0) == 0 || h.rfind("tcp/", 0) == 0) h = h.substr(4);
    if (!h.empty() && h[0] == '[') {
      h = h.substr(1, h.find(']') == std::string::npos ? std::string::npos : h.find(']') - 1);
    } else if (std::count(h.begin(), h.end(), ':') == 1) {
      h = h.substr(0, h.find(':'));
    }
    hosts.push_back(h);
  }
  return hosts;
}

/// Every peer of a user XML must resolve at start-up. Cyclone itself only warns about a peer
/// it cannot resolve ("add_peer_addresses: ...: unknown address") and runs on without it, so a
/// misspelt host name or a container whose peer does not exist would wait forever, silently;
/// this makes it an error (exit 1 in every service, which a restart policy can act on).
/// A name is retried for up to kPeerResolveWait: containers started together (compose) get
/// their names in the network's DNS one after the other, within a few seconds.
constexpr auto kPeerResolveWait = std::chrono::seconds(5);
Status check_peers(const std::string& xml) {
  std::string text = xml;
  if (xml.empty()) return Ok{};
  if (xml[0] != '<') {
    std::ifstream f(xml);
    std::ostringstream ss;
    ss << f.rdbuf();
    text = ss.str();
  }
  for (const std::string& h : peer_hosts(text)) {
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_DGRAM;
    int rc = EAI_NONAME;
    for (auto deadline = std::chrono::steady_clock::now() + kPeerResolveWait; !h.empty();) {
      addrinfo* res = nullptr;
      rc = ::getaddrinfo(h.c_str(), nullptr, &hints, &res);
      if (res != nullptr) ::freeaddrinfo(res);
      if (rc == 0 || std::chrono::steady_clock::now() >= deadline) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(250));
    }
    if (rc != 0) {
      return make_error("bad_dds_xml",
                        (xml[0] == '<' ? std::string("inline XML") : xml) +
                            ":Discovery/Peers/Peer: address '" + h +
                            "' does not resolve: " + ::gai_strerror(rc) +
                            " within 5 s (allowed: an IP address or a host name that resolves at start-up)",
                        xml);
    }
  }
  return Ok{};
}

/// One Cyclone domain entity per domain id per process, shared by its participants.
class DomainRegistry {
 public:
  static DomainRegistry& get() {
    static DomainRegistry r;
    return r;
  }
  Status acquire(int32_t id, const std::string& xml) {
    std::lock_guard lk(mu_);
    auto it = domains_.find(id);
    if (it != domains_.end()) {
      ++it->second.refs;
      return Ok{};
    }
    // A user XML replaces the built-in default (Cyclone would merge lists such as
    // Interfaces and Peers, and the same interface may not be selected twice).
    if (auto st = check_peers(xml); !st.ok()) return st;
    std::string cfg = kDefaultConfig;
    if (!xml.empty()) cfg = (xml[0] == '<') ? xml : "file://" + xml;
    dds_entity_t d = dds_create_domain(static_cast<dds_domainid_t>(id), cfg.c_str());
    if (d < 0) {
      return make_error("bad_dds_xml",
                        "Cyclone DDS rejected its configuration" +
                            (xml.empty() ? std::string(" (built-in default)")
                                         : " from vendor XML '" + xml + "'") +
                            ": " + rc_text(d) +
                            " (allowed: a well-formed Cyclone DDS <CycloneDDS> XML file)",
                        xml);
    }
    domains_[id] = {d, 1};
    return Ok{};
  }
  void release(int32_t id) {
    std::lock_guard lk(mu_);
    auto it = domains_.find(id);
    if (it == domains_.end()) return;
    if (--it->second.refs == 0) {
      dds_delete(it->second.entity);
      domains_.erase(it);
    }
  }

 private:
  struct Entry {
    dds_entity_t entity;
    int refs;
  };
  std::mutex mu_;
  std::map<int32_t, Entry> domains_;
};

dds_qos_t* make_qos(const Qos& q) {
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos,
                       q.reliability == Qos::Reliability::kReliable ? DDS_RELIABILITY_RELIABLE
                                                                    : DDS_RELIABILITY_BEST_EFFORT,
                       DDS_SECS(10));
  dds_qset_durability(qos, q.durability == Qos::Durability::kTransientLocal
                               ? DDS_DURABILITY_TRANSIENT_LOCAL
                               : DDS_DURABILITY_VOLATILE);
  if (q.history == Qos::History::kKeepAll) {
    dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
  } else {
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, q.depth > 0 ? q.depth : 1);
  }
  // XCDR1 only: Fast DDS 2.9 does not read XCDR2 (one-sided match, no data).
  dds_data_representation_id_t rep[] = {DDS_DATA_REPRESENTATION_XCDR1};
  dds_qset_data_representation(qos, 1, rep);
  return qos;
}

// ---------------------------------------------------------------------------------------------
// Entities
// ---------------------------------------------------------------------------------------------

class CyParticipant;

class CyWriter final : public WriterImpl {
 public:
  CyWriter(std::shared_ptr<Participant> keep, TypeId type, dds_entity_t writer)
      : keep_(std::move(keep)), type_(type), writer_(writer) {}
  ~CyWriter() override { dds_delete(writer_); }

  Status write(const void* sample) override {
    dds_return_t rc = with_type(type_, [&](auto tag) {
      using D = typename decltype(tag)::type;
      typename Cy<D>::C c{};
      ToC to;
      copy_fields(to, *static_cast<const D*>(sample), c);
      return dds_write(writer_, &c);
    });
    if (rc != DDS_RETCODE_OK) {
      return make_error("write_failed", "dds_write failed: " + rc_text(rc));
    }
    return Ok{};
  }
  int matched_readers() const override {
    dds_publication_matched_status_t st{};
    if (dds_get_publication_matched_status(writer_, &st) != DDS_RETCODE_OK) return 0;
    return static_cast<int>(st.current_count);
  }

 private:
  std::shared_ptr<Participant> keep_;
  TypeId type_;
  dds_entity_t writer_;
};

class CySubscription final : public Subscription {
 public:
  CySubscription(std::shared_ptr<CyParticipant> keep, TypeId type, dds_entity_t participant,
                 dds_entity_t reader, detail::SampleCallback cb);
  ~CySubscription() override;
  int matched_writers() const override {
    dds_subscription_matched_status_t st{};
    if (dds_get_subscription_matched_status(reader_, &st) != DDS_RETCODE_OK) return 0;
    return static_cast<int>(st.current_count);
  }
  uint64_t received() const override { return received_.load(); }
  /// Stops the thread and deletes the reader; idempotent.
  void stop();

 private:
  void run();
  void drain();

  std::shared_ptr<CyParticipant> keep_;
  TypeId type_;
  dds_entity_t reader_, readcond_ = 0, guard_ = 0, waitset_ = 0;
  detail::SampleCallback cb_;
  std::atomic<uint64_t> received_{0};
  std::atomic<bool> stop_{false};
  std::mutex stop_mu_;
  bool stopped_ = false;
  std::thread thread_;
};

class CyParticipant final : public Participant {
 public:
  CyParticipant(int32_t domain, dds_entity_t p) : domain_(domain), participant_(p) {}
  ~CyParticipant() override { shutdown(); }

  Vendor vendor() const override { return Vendor::kCyclone; }
  int32_t domain_id() const override { return domain_; }

  void shutdown() override {
    if (!subs_.close()) return;
    dds_delete(participant_);
    DomainRegistry::get().release(domain_);
  }

  void add(CySubscription* s) { subs_.add(s); }
  void remove(CySubscription* s) { subs_.remove(s); }

 protected:
  Result<dds_entity_t> topic(TypeId type, const std::string& name) {
    dds_entity_t t = dds_create_topic(participant_, descriptor(type), name.c_str(), nullptr, nullptr);
    if (t < 0) {
      return make_error("topic_failed", "cannot create topic '" + name + "': " + rc_text(t));
    }
    return t;
  }

  Result<std::unique_ptr<WriterImpl>> create_writer(TypeId type, const std::string& name,
                                                    const Qos& q) override {
    if (is_down()) return make_error("shut_down", "participant is shut down");
    auto t = topic(type, name);
    if (!t.ok()) return t.error();
    dds_qos_t* qos = make_qos(q);
    dds_entity_t w = dds_create_writer(participant_, t.value(), qos, nullptr);
    dds_delete_qos(qos);
    if (w < 0) return make_error("writer_failed", "cannot create writer on '" + name + "': " + rc_text(w));
    return std::unique_ptr<WriterImpl>(std::make_unique<CyWriter>(shared_from_this(), type, w));
  }

  Result<std::unique_ptr<Subscription>> create_reader(TypeId type, const std::string& name,
                                                      const Qos& q,
                                                      detail::SampleCallback cb) override {
    if (is_down()) return make_error("shut_down", "participant is shut down");
    auto t = topic(type, name);
    if (!t.ok()) return t.error();
    dds_qos_t* qos = make_qos(q);
    dds_entity_t r = dds_create_reader(participant_, t.value(), qos, nullptr);
    dds_delete_qos(qos);
    if (r < 0) return make_error("reader_failed", "cannot create reader on '" + name + "': " + rc_text(r));
    auto self = std::static_pointer_cast<CyParticipant>(shared_from_this());
    return std::unique_ptr<Subscription>(
        std::make_unique<CySubscription>(self, type, participant_, r, std::move(cb)));
  }

 private:
  bool is_down() const { return subs_.closed(); }
  int32_t domain_;
  dds_entity_t participant_;
  Subscriptions<CySubscription> subs_;
};

CySubscription::CySubscription(std::shared_ptr<CyParticipant> keep, TypeId type,
                               dds_entity_t participant, dds_entity_t reader,
                               detail::SampleCallback cb)
    : keep_(std::move(keep)), type_(type), reader_(reader), cb_(std::move(cb)) {
  readcond_ = dds_create_readcondition(reader_, DDS_ANY_STATE);
  guard_ = dds_create_guardcondition(participant);
  waitset_ = dds_create_waitset(participant);
  dds_waitset_attach(waitset_, readcond_, 1);
  dds_waitset_attach(waitset_, guard_, 0);
  keep_->add(this);
  thread_ = std::thread([this] { run(); });
}

CySubscription::~CySubscription() {
  stop();
  keep_->remove(this);
}

void CySubscription::stop() {
  std::lock_guard lk(stop_mu_);
  if (stopped_) return;
  stopped_ = true;
  stop_ = true;
  dds_set_guardcondition(guard_, true);
  if (thread_.joinable()) thread_.join();
  dds_delete(waitset_);
  dds_delete(readcond_);
  dds_delete(guard_);
  dds_delete(reader_);
}

void CySubscription::run() {
  while (!stop_.load()) {
    dds_attach_t triggered[2];
    dds_return_t n = dds_waitset_wait(waitset_, triggered, 2, DDS_MSECS(500));
    if (n < 0 || stop_.load()) break;
    if (n > 0) drain();
  }
}

void CySubscription::drain() {
  with_type(type_, [&](auto tag) {
    using D = typename decltype(tag)::type;
    using C = typename Cy<D>::C;
    constexpr int kBatch = 16;
    for (int round = 0; round < 1000 && !stop_.load(); ++round) {
      void* samples[kBatch] = {nullptr};
      dds_sample_info_t infos[kBatch];
      dds_return_t n = dds_take(reader_, samples, infos, kBatch, kBatch);
      if (n <= 0) return;
      for (int i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        D d{};
        FromC from;
        copy_fields(from, *static_cast<const C*>(samples[i]), d);
        received_.fetch_add(1);
        try {
          cb_(&d);
        } catch (const std::exception& e) {
          std::fprintf(stderr, "pitsense::bus: subscription callback threw: %s\n", e.what());
        }
      }
      dds_return_loan(reader_, samples, n);
      if (n < kBatch) return;
    }
  });
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Entry points
// ---------------------------------------------------------------------------------------------

Result<std::shared_ptr<Participant>> create_cyclone(const ParticipantOptions& o) {
  auto st = DomainRegistry::get().acquire(o.domain_id, o.xml_file);
  if (!st.ok()) return st.error();
  dds_qos_t* qos = dds_create_qos();
  dds_qset_entity_name(qos, o.name.c_str());
  std::string secure;
  if (!o.security_dir.empty()) {
    // DDS Security per participant (QoS properties): the domain's governance decides what is
    // encrypted; the participant's identity and permissions come from its own folder.
    auto files = security_files(o);
    if (!files.ok()) {
      dds_delete_qos(qos);
      DomainRegistry::get().release(o.domain_id);
      return files.error();
    }
    for (const auto& [k, v] : cyclone_security_properties(files.value())) dds_qset_prop(qos, k.c_str(), v.c_str());
    secure = " with DDS Security identity '" + files->identity + "' from " + o.security_dir;
  }
  dds_entity_t p = dds_create_participant(static_cast<dds_domainid_t>(o.domain_id), qos, nullptr);
  dds_delete_qos(qos);
  if (p < 0) {
    DomainRegistry::get().release(o.domain_id);
    return make_error("participant_failed", "cannot create Cyclone DDS participant on domain " +
                                                std::to_string(o.domain_id) + secure + ": " + rc_text(p));
  }
  return std::shared_ptr<Participant>(std::make_shared<CyParticipant>(o.domain_id, p));
}

Result<std::vector<uint8_t>> cyclone_serialize(TypeId type, const void* sample) {
  return with_type(type, [&](auto tag) -> Result<std::vector<uint8_t>> {
    using D = typename decltype(tag)::type;
    typename Cy<D>::C c{};
    ToC to;
    copy_fields(to, *static_cast<const D*>(sample), c);
    dds_ostream_t os;
    dds_ostream_init(&os, 0, CDR_ENC_VERSION_1);
    dds_stream_write(&os, reinterpret_cast<const char*>(&c), Cy<D>::desc()->m_ops);
    std::vector<uint8_t> out{0x00, 0x01, 0x00, 0x00};  // CDR_LE, XCDR1
    out.insert(out.end(), os.m_buffer, os.m_buffer + os.m_index);
    dds_ostream_fini(&os);
    return out;
  });
}

Status cyclone_validate(TypeId type, std::span<const uint8_t> cdr) {
  if (cdr.size() < 4 || cdr[0] != 0x00 || (cdr[1] != 0x00 && cdr[1] != 0x01)) {
    return make_error("bad_cdr", "CDR needs a 4-byte XCDR1 encapsulation header (CDR_BE/CDR_LE)");
  }
  // Every bus type has fields; an empty body would also hand Cyclone's normalizer a null buffer.
  if (cdr.size() == 4) return make_error("bad_cdr", "CDR without data after its encapsulation header");
  std::vector<char> body(cdr.begin() + 4, cdr.end());
  uint32_t off = 0;
  const dds_topic_descriptor_t* d = descriptor(type);
  if (dds_stream_normalize_data(body.data(), &off, static_cast<uint32_t>(body.size()),
                                cdr[1] == 0x00, CDR_ENC_VERSION_1, d->m_ops) == nullptr) {
    return make_error("bad_cdr", "malformed CDR for " + std::string(d->m_typename));
  }
  return Ok{};
}

Status cyclone_deserialize(TypeId type, std::span<const uint8_t> cdr, void* sample) {
  if (cdr.size() < 4 || cdr[0] != 0x00 || (cdr[1] != 0x00 && cdr[1] != 0x01)) {
    return make_error("bad_cdr", "CDR needs a 4-byte XCDR1 encapsulation header (CDR_BE/CDR_LE)");
  }
  // Every bus type has fields; an empty body would also hand Cyclone's normalizer a null buffer.
  if (cdr.size() == 4) return make_error("bad_cdr", "CDR without data after its encapsulation header");
  const bool bswap = cdr[1] == 0x00;  // big-endian data on this little-endian host
  std::vector<char> body(cdr.begin() + 4, cdr.end());
  const uint32_t size = static_cast<uint32_t>(body.size());
  return with_type(type, [&](auto tag) -> Status {
    using D = typename decltype(tag)::type;
    using C = typename Cy<D>::C;
    const uint32_t* ops = Cy<D>::desc()->m_ops;
    uint32_t off = 0;
    if (dds_stream_normalize_data(body.data(), &off, size, bswap, CDR_ENC_VERSION_1, ops) == nullptr) {
      return make_error("bad_cdr", "malformed CDR for " + std::string(Cy<D>::desc()->m_typename));
    }
    dds_istream_t is;
    dds_istream_init(&is, size, body.data(), CDR_ENC_VERSION_1);
    C c{};
    dds_stream_read(&is, reinterpret_cast<char*>(&c), ops);
    FromC from;
    copy_fields(from, c, *static_cast<D*>(sample));
    dds_stream_free_sample(&c, ops);
    dds_istream_fini(&is);
    return Ok{};
  });
}

}  // namespace pitsense::bus::internal
