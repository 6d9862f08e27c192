// OVERVIEW
// Fast DDS backend (types from fastddsgen). Conversions domain <-> generated C++ classes live
// here and nowhere else. Defaults are hardened (SECURITY): without a user XML profile the
// participant has only a UDPv4 transport allow-listed to 127.0.0.1, no shared memory and no
// multicast locators, unicast discovery to 127.0.0.1 (the RTPS port mapping Cyclone uses).
// A user XML profile file (loaded as the default profile) replaces all of that.
// Threading: Fast DDS listeners only wake the subscription's own thread, which takes samples
// and runs the callback.
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <map>
#include <mutex>
#include <shared_mutex>
#include <thread>

#include "diagnostic_msgs/msg/DiagnosticArrayPubSubTypes.h"
#include "geometry_msgs/msg/PoseWithCovarianceStampedPubSubTypes.h"
#include "geometry_msgs/msg/TransformStampedPubSubTypes.h"
#include "internal.hpp"
#include "walk.hpp"
#include "nav_msgs/msg/OdometryPubSubTypes.h"
#include "pitsense_msgs/msg/ScanFramePubSubTypes.h"
#include "pitsense_msgs/msg/TimeSyncStatusPubSubTypes.h"
#include "sensor_msgs/msg/ImuPubSubTypes.h"
#include "sensor_msgs/msg/LaserScanPubSubTypes.h"
#include "sensor_msgs/msg/NavSatFixPubSubTypes.h"
#include "sensor_msgs/msg/PointCloud2PubSubTypes.h"
#include "tf2_msgs/msg/TFMessagePubSubTypes.h"

namespace pitsense::bus::internal {
namespace {

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
namespace bi = builtin_interfaces::msg::dds_;

// ---------------------------------------------------------------------------------------------
// Conversions
// ---------------------------------------------------------------------------------------------

/// Domain <-> fastddsgen class, both ways: fastddsgen's members are std::string, std::array and
/// std::vector of the same element types, so a plain assignment copies all but a stamp and a
/// sequence of structs.
struct Copy {
  template <class A, class B>
  void copy(const A& from, B& to) { to = from; }
  void copy(const UtcTime& d, bi::Time_& f) {
    const auto t = to_ros_time(d);
    f.sec(t.sec);
    f.nanosec(t.nanosec);
  }
  void copy(const bi::Time_& f, UtcTime& d) { d = from_ros_time(f.sec(), f.nanosec()); }
  template <class A, class B>
    requires(msg::Mapped<A> || msg::Mapped<B>)
  void copy(const std::vector<A>& from, std::vector<B>& to) {
    to.resize(from.size());
    for (size_t i = 0; i < from.size(); ++i) copy_fields(*this, from[i], to[i]);
  }
};

template <class D>
struct Fa;
#define FA_TYPE(D, pkg, name)                       \
  template <>                                       \
  struct Fa<msg::D> {                               \
    using F = ::pkg::msg::dds_::name##_;            \
    using PubSub = ::pkg::msg::dds_::name##_PubSubType; \
  };
PITSENSE_BUS_TYPES(FA_TYPE)
#undef FA_TYPE

dds::TopicDataType* make_pubsub(TypeId id) {
  return with_type(id, [](auto tag) -> dds::TopicDataType* {
    return new typename Fa<typename decltype(tag)::type>::PubSub();
  });
}

// ---------------------------------------------------------------------------------------------
// QoS and participant defaults
// ---------------------------------------------------------------------------------------------

constexpr uint32_t kSocketBuffer = 4u << 20;  // 208 KiB default is ~9x slower on 1 MiB samples

template <class EndpointQos>
void apply_common(EndpointQos& q, const Qos& p) {
  q.reliability().kind = p.reliability == Qos::Reliability::kReliable
                             ? dds::RELIABLE_RELIABILITY_QOS
                             : dds::BEST_EFFORT_RELIABILITY_QOS;
  q.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(10, 0);
  q.durability().kind = p.durability == Qos::Durability::kTransientLocal
                            ? dds::TRANSIENT_LOCAL_DURABILITY_QOS
                            : dds::VOLATILE_DURABILITY_QOS;
  q.history().kind = p.history == Qos::History::kKeepAll ? dds::KEEP_ALL_HISTORY_QOS
                                                          : dds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = p.depth > 0 ? p.depth : 1;
  q.endpoint().history_memory_policy = rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  if constexpr (requires { q.representation(); }) {
    q.representation().m_value.clear();
    q.representation().m_value.push_back(dds::XCDR_DATA_REPRESENTATION);
  } else {
    q.type_consistency().representation.m_value.clear();
    q.type_consistency().representation.m_value.push_back(dds::XCDR_DATA_REPRESENTATION);
  }
}

dds::DomainParticipantQos hardened_participant_qos(const std::string& name) {
  dds::DomainParticipantQos pq;
  pq.name(name);
  pq.transport().use_builtin_transports = false;
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList = {"127.0.0.1"};
  udp->sendBufferSize = kSocketBuffer;
  udp->receiveBufferSize = kSocketBuffer;
  udp->maxInitialPeersRange = 32;
  pq.transport().user_transports.push_back(udp);
  pq.transport().send_socket_buffer_size = kSocketBuffer;
  pq.transport().listen_socket_buffer_size = kSocketBuffer;
  rtps::Locator_t lo;
  lo.kind = LOCATOR_KIND_UDPv4;
  eprosima::fastrtps::rtps::IPLocator::setIPv4(lo, 127, 0, 0, 1);
  auto& b = pq.wire_protocol().builtin;
  b.initialPeersList.clear();
  b.initialPeersList.push_back(lo);
  b.metatrafficMulticastLocatorList.clear();
  b.metatrafficUnicastLocatorList.clear();
  b.metatrafficUnicastLocatorList.push_back(lo);
  pq.wire_protocol().default_unicast_locator_list.clear();
  pq.wire_protocol().default_unicast_locator_list.push_back(lo);
  pq.wire_protocol().default_multicast_locator_list.clear();
  return pq;
}

// ---------------------------------------------------------------------------------------------
// Entities
// ---------------------------------------------------------------------------------------------

class FaParticipant;

class FaWriter final : public WriterImpl {
 public:
  FaWriter(std::shared_ptr<FaParticipant> keep, TypeId type, dds::DataWriter* w, bool reliable)
      : keep_(std::move(keep)), type_(type), writer_(w), reliable_(reliable) {}
  ~FaWriter() override;
  Status write(const void* sample) override;
  Status write_now(const void* sample) {
    if (reliable_) heartbeat_new_readers();
    bool ok = with_type(type_, [&](auto tag) {
      using D = typename decltype(tag)::type;
      typename Fa<D>::F f;
      Copy c;
      copy_fields(c, *static_cast<const D*>(sample), f);
      return writer_->write(&f);
    });
    if (!ok) return make_error("write_failed", "Fast DDS DataWriter::write failed");
    return Ok{};
  }
  int matched_readers() const override;
  int matched_now() const {
    dds::PublicationMatchedStatus st;
    if (writer_->get_publication_matched_status(st) != ReturnCode_t::RETCODE_OK) return 0;
    return st.current_count;
  }

 private:
  /// A Cyclone volatile reader takes the first HEARTBEAT it processes from a non-Cyclone writer
  /// as the start of the session: every sample up to that heartbeat's last sequence number
  /// that it has not completely received is dropped (a GAP), and it acknowledges them. Fast
  /// DDS sends its one initial heartbeat on matching, often before the Cyclone side has
  /// discovered the writer (ignored), and then piggybacks the next one on the first sample's
  /// fragments: the first large sample after matching was lost (README, "Interop facts").
  /// So for kNewReaderWindow after a reader matched, every write is preceded by an explicit
  /// heartbeat (assert_liveliness sends one to all readers of a MANUAL_BY_TOPIC writer), and
  /// the first heartbeat a new Cyclone reader sees never covers a sample still in flight.
  void heartbeat_new_readers() {
    dds::PublicationMatchedStatus st;
    if (writer_->get_publication_matched_status(st) != ReturnCode_t::RETCODE_OK) return;
    const auto now = std::chrono::steady_clock::now().time_since_epoch().count();
    if (st.total_count != seen_matches_.exchange(st.total_count)) {
      heartbeat_until_ = now + std::chrono::steady_clock::duration(kNewReaderWindow).count();
    }
    if (now < heartbeat_until_.load()) writer_->assert_liveliness();
  }
  static constexpr std::chrono::seconds kNewReaderWindow{1};

  std::shared_ptr<FaParticipant> keep_;
  TypeId type_;
  dds::DataWriter* writer_;
  bool reliable_;
  std::atomic<int32_t> seen_matches_{0};
  std::atomic<std::chrono::steady_clock::rep> heartbeat_until_{0};
};

class FaSubscription final : public Subscription, public dds::DataReaderListener {
 public:
  FaSubscription(std::shared_ptr<FaParticipant> keep, TypeId type, detail::SampleCallback cb)
      : keep_(std::move(keep)), type_(type), cb_(std::move(cb)) {}
  ~FaSubscription() override;
  void start(dds::DataReader* r) {
    reader_ = r;
    thread_ = std::thread([this] { run(); });
  }
  int matched_writers() const override {
    dds::SubscriptionMatchedStatus st;
    if (reader_ == nullptr || reader_->get_subscription_matched_status(st) != ReturnCode_t::RETCODE_OK) return 0;
    return st.current_count;
  }
  uint64_t received() const override { return received_.load(); }
  void on_data_available(dds::DataReader*) override {
    {
      std::lock_guard lk(mu_);
      pending_ = true;
    }
    cv_.notify_one();
  }
  /// Stops the thread (the reader itself is deleted by the owner); idempotent.
  void stop() {
    {
      std::lock_guard lk(mu_);
      stop_ = true;
    }
    cv_.notify_one();
    std::lock_guard jl(join_mu_);
    if (thread_.joinable()) thread_.join();
  }
  dds::DataReader* reader() const { return reader_; }

 private:
  void run() {
    with_type(type_, [&](auto tag) {
      using D = typename decltype(tag)::type;
      typename Fa<D>::F f;
      for (;;) {
        {
          std::unique_lock lk(mu_);
          cv_.wait_for(lk, std::chrono::milliseconds(200), [&] { return pending_ || stop_; });
          if (stop_) return;
          pending_ = false;
        }
        dds::SampleInfo info;
        while (!stopping() && reader_->take_next_sample(&f, &info) == ReturnCode_t::RETCODE_OK) {
          if (!info.valid_data) continue;
          D d{};
          Copy c;
          copy_fields(c, f, d);
          received_.fetch_add(1);
          try {
            cb_(&d);
          } catch (const std::exception& e) {
            std::fprintf(stderr, "pitsense::bus: subscription callback threw: %s\n", e.what());
          }
        }
      }
    });
  }
  bool stopping() {
    std::lock_guard lk(mu_);
    return stop_;
  }

  std::shared_ptr<FaParticipant> keep_;
  TypeId type_;
  detail::SampleCallback cb_;
  dds::DataReader* reader_ = nullptr;
  std::atomic<uint64_t> received_{0};
  std::mutex mu_, join_mu_;
  std::condition_variable cv_;
  bool pending_ = true;  // drain once at start (transient-local history)
  bool stop_ = false;
  std::thread thread_;
};

class FaParticipant final : public Participant {
 public:
  FaParticipant(int32_t domain, dds::DomainParticipant* p) : domain_(domain), p_(p) {}
  ~FaParticipant() override { shutdown(); }
  Vendor vendor() const override { return Vendor::kFastDds; }
  int32_t domain_id() const override { return domain_; }

  void shutdown() override {
    if (!subs_.close()) return;
    std::unique_lock life(life_mu_);
    entities_gone_ = true;
    std::lock_guard lk(mu_);
    p_->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(p_);
    p_ = nullptr;
  }

  /// Runs f() unless the participant is shut down (its entities are gone then).
  /// Writers share life_mu_, so they run concurrently; shutdown() takes it exclusively.
  template <class F, class R>
  R unless_down(F&& f, R if_down) {
    std::shared_lock lk(life_mu_);
    return entities_gone_ ? if_down : f();
  }
  void delete_writer(dds::DataWriter* w) {
    std::lock_guard lk(mu_);
    if (subs_.closed()) return;
    publisher_->delete_datawriter(w);
  }
  void delete_reader(FaSubscription* s) {
    s->stop();
    subs_.remove(s);
    std::lock_guard lk(mu_);
    if (subs_.closed() || s->reader() == nullptr) return;
    subscriber_->delete_datareader(s->reader());
  }

 protected:
  Result<dds::Topic*> topic(TypeId type, const std::string& name) {
    // Called with mu_ held.
    auto it = topics_.find(name);
    if (it != topics_.end()) return it->second;
    dds::TypeSupport ts(make_pubsub(type));
    std::string type_name = ts.get_type_name();
    if (!registered_.count(type_name)) {
      if (ts.register_type(p_) != ReturnCode_t::RETCODE_OK) {
        return make_error("type_failed", "cannot register type " + type_name);
      }
      registered_.insert({type_name, ts});
    }
    dds::Topic* t = p_->create_topic(name, type_name, dds::TOPIC_QOS_DEFAULT);
    if (t == nullptr) return make_error("topic_failed", "cannot create topic '" + name + "'");
    topics_[name] = t;
    return t;
  }
  Status ensure_pubsub() {
    if (publisher_ == nullptr) publisher_ = p_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
    if (subscriber_ == nullptr) subscriber_ = p_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
    if (publisher_ == nullptr || subscriber_ == nullptr) {
      return make_error("participant_failed", "cannot create Fast DDS publisher/subscriber");
    }
    return Ok{};
  }

  Result<std::unique_ptr<WriterImpl>> create_writer(TypeId type, const std::string& name,
                                                    const Qos& q) override {
    std::lock_guard lk(mu_);
    if (subs_.closed()) return make_error("shut_down", "participant is shut down");
    if (auto st = ensure_pubsub(); !st.ok()) return st.error();
    auto t = topic(type, name);
    if (!t.ok()) return t.error();
    dds::DataWriterQos wq = publisher_->get_default_datawriter_qos();
    apply_common(wq, q);
    // A Cyclone reader acks a Fast writer only on its heartbeat: 3 s default is far too slow.
    wq.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 100'000'000);
    // MANUAL_BY_TOPIC (infinite lease, so never "lost"): assert_liveliness() then sends a
    // heartbeat, which FaWriter uses right after a reader matched (see heartbeat_new_readers).
    wq.liveliness().kind = dds::MANUAL_BY_TOPIC_LIVELINESS_QOS;
    dds::DataWriter* w = publisher_->create_datawriter(t.value(), wq);
    if (w == nullptr) return make_error("writer_failed", "cannot create writer on '" + name + "'");
    auto self = std::static_pointer_cast<FaParticipant>(shared_from_this());
    return std::unique_ptr<WriterImpl>(
        std::make_unique<FaWriter>(self, type, w, q.reliability == Qos::Reliability::kReliable));
  }

  Result<std::unique_ptr<Subscription>> create_reader(TypeId type, const std::string& name,
                                                      const Qos& q,
                                                      detail::SampleCallback cb) override {
    std::unique_lock lk(mu_);
    if (subs_.closed()) return make_error("shut_down", "participant is shut down");
    if (auto st = ensure_pubsub(); !st.ok()) return st.error();
    auto t = topic(type, name);
    if (!t.ok()) return t.error();
    dds::DataReaderQos rq = subscriber_->get_default_datareader_qos();
    apply_common(rq, q);
    auto self = std::static_pointer_cast<FaParticipant>(shared_from_this());
    auto sub = std::make_unique<FaSubscription>(self, type, std::move(cb));
    dds::DataReader* r = subscriber_->create_datareader(t.value(), rq, sub.get(),
                                                        dds::StatusMask::data_available());
    if (r == nullptr) {  // ~FaSubscription (delete_reader) takes mu_
      lk.unlock();
      return make_error("reader_failed", "cannot create reader on '" + name + "'");
    }
    if (!subs_.add(sub.get())) {  // shut down meanwhile: ~FaSubscription needs mu_
      subscriber_->delete_datareader(r);
      lk.unlock();
      return make_error("shut_down", "participant is shut down");
    }
    sub->start(r);
    return std::unique_ptr<Subscription>(std::move(sub));
  }

 private:
  int32_t domain_;
  dds::DomainParticipant* p_;
  dds::Publisher* publisher_ = nullptr;
  dds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, dds::Topic*> topics_;
  std::map<std::string, dds::TypeSupport> registered_;
  std::mutex mu_;  // entities, publisher_, subscriber_, topics_
  std::shared_mutex life_mu_;
  bool entities_gone_ = false;
  Subscriptions<FaSubscription> subs_;
};

FaWriter::~FaWriter() { keep_->delete_writer(writer_); }
Status FaWriter::write(const void* sample) {
  return keep_->unless_down([&] { return write_now(sample); },
                            Status(make_error("shut_down", "participant is shut down")));
}
int FaWriter::matched_readers() const {
  return keep_->unless_down([&] { return matched_now(); }, 0);
}
FaSubscription::~FaSubscription() { keep_->delete_reader(this); }

std::mutex g_factory_mu;  // XML profile loading changes the factory's defaults
constexpr const char* kFastDdsProfile = "pitsense";  // participant profile read from a user XML

}  // namespace

// ---------------------------------------------------------------------------------------------
// Entry points
// ---------------------------------------------------------------------------------------------

Result<std::shared_ptr<Participant>> create_fastdds(const ParticipantOptions& o) {
  std::lock_guard lk(g_factory_mu);
  auto* factory = dds::DomainParticipantFactory::get_instance();
  dds::DomainParticipantQos pq;
  if (!o.xml_file.empty()) {
    if (factory->load_XML_profiles_file(o.xml_file) != ReturnCode_t::RETCODE_OK) {
      return make_error("bad_dds_xml",
                        "Fast DDS could not load the vendor XML '" + o.xml_file +
                            "' (allowed: a well-formed Fast DDS <profiles> XML file)",
                        o.xml_file);
    }
    // The participant QoS comes from the profile named "pitsense" (every shipped file has one).
    // get_default_participant_qos() does NOT pick up a loaded file's default profile in
    // Fast DDS 2.9.1: the participant silently ran on Fast DDS's own defaults (0.0.0.0,
    // multicast), which a single malformed datagram from the network aborts (docs/deployment.md).
    if (factory->get_participant_qos_from_profile(kFastDdsProfile, pq) != ReturnCode_t::RETCODE_OK) {
      return make_error("bad_dds_xml",
                        "Fast DDS XML '" + o.xml_file + "' has no <participant profile_name=\"" +
                            kFastDdsProfile + "\"> (allowed: a <profiles> file with that profile, "
                            "see deploy/dds/fastdds-local.xml)",
                        o.xml_file);
    }
    if (pq.name().to_string().empty() || pq.name().to_string() == "RTPSParticipant") pq.name(o.name);
  } else {
    pq = hardened_participant_qos(o.name);
  }
  dds::DomainParticipant* p = factory->create_participant(static_cast<dds::DomainId_t>(o.domain_id), pq);
  if (p == nullptr) {
    return make_error("participant_failed",
                      "cannot create Fast DDS participant on domain " + std::to_string(o.domain_id));
  }
  return std::shared_ptr<Participant>(std::make_shared<FaParticipant>(o.domain_id, p));
}

Result<std::vector<uint8_t>> fastdds_serialize(TypeId type, const void* sample) {
  return with_type(type, [&](auto tag) -> Result<std::vector<uint8_t>> {
    using D = typename decltype(tag)::type;
    typename Fa<D>::F f;
    Copy c;
    copy_fields(c, *static_cast<const D*>(sample), f);
    typename Fa<D>::PubSub ps;
    rtps::SerializedPayload_t payload(ps.getSerializedSizeProvider(&f)());
    if (!ps.serialize(&f, &payload)) return make_error("serialize_failed", "fastcdr serialize failed");
    return std::vector<uint8_t>(payload.data, payload.data + payload.length);
  });
}

Status fastdds_deserialize(TypeId type, std::span<const uint8_t> cdr, void* sample) {
  if (cdr.size() < 4 || cdr[0] != 0x00 || (cdr[1] != 0x00 && cdr[1] != 0x01)) {
    return make_error("bad_cdr", "CDR needs a 4-byte XCDR1 encapsulation header (CDR_BE/CDR_LE)");
  }
  // fastcdr 1.0 resizes a sequence to the count it reads before checking the buffer: a bogus
  // count would allocate gigabytes. Validate lengths and bounds first.
  if (auto st = cyclone_validate(type, cdr); !st.ok()) return st;
  return with_type(type, [&](auto tag) -> Status {
    using D = typename decltype(tag)::type;
    typename Fa<D>::F f;
    typename Fa<D>::PubSub ps;
    rtps::SerializedPayload_t payload(static_cast<uint32_t>(cdr.size()));
    std::memcpy(payload.data, cdr.data(), cdr.size());
    payload.length = static_cast<uint32_t>(cdr.size());
    bool ok = false;
    try {
      ok = ps.deserialize(&payload, &f);
    } catch (const std::exception&) {
      ok = false;
    }
    if (!ok) return make_error("bad_cdr", "malformed CDR for " + std::string(ps.getName()));
    Copy c;
    copy_fields(c, f, *static_cast<D*>(sample));
    return Ok{};
  });
}

}  // namespace pitsense::bus::internal
