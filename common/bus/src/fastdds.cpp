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
namespace sm = std_msgs::msg::dds_;
namespace gm = geometry_msgs::msg::dds_;
namespace nm = nav_msgs::msg::dds_;
namespace sen = sensor_msgs::msg::dds_;
namespace dm = diagnostic_msgs::msg::dds_;
namespace pm = pitsense_msgs::msg::dds_;
namespace tm2 = tf2_msgs::msg::dds_;

// ---------------------------------------------------------------------------------------------
// Conversions
// ---------------------------------------------------------------------------------------------

void to_f(const msg::Header& d, sm::Header_& f) {
  auto t = to_ros_time(d.stamp);
  f.stamp().sec(t.sec);
  f.stamp().nanosec(t.nanosec);
  f.frame_id(d.frame_id);
}
void from_f(const sm::Header_& f, msg::Header& d) {
  d.stamp = from_ros_time(f.stamp().sec(), f.stamp().nanosec());
  d.frame_id = f.frame_id();
}
template <class F, class D>
void xyz_in(F& f, const D& d) {
  f.x(d.x);
  f.y(d.y);
  f.z(d.z);
}
template <class F, class D>
void xyz_out(const F& f, D& d) {
  d.x = f.x();
  d.y = f.y();
  d.z = f.z();
}
void to_f(const msg::Quaternion& d, gm::Quaternion_& f) {
  xyz_in(f, d);
  f.w(d.w);
}
void from_f(const gm::Quaternion_& f, msg::Quaternion& d) {
  xyz_out(f, d);
  d.w = f.w();
}
void to_f(const msg::PoseWithCovariance& d, gm::PoseWithCovariance_& f) {
  xyz_in(f.pose().position(), d.pose.position);
  to_f(d.pose.orientation, f.pose().orientation());
  f.covariance(d.covariance);
}
void from_f(const gm::PoseWithCovariance_& f, msg::PoseWithCovariance& d) {
  xyz_out(f.pose().position(), d.pose.position);
  from_f(f.pose().orientation(), d.pose.orientation);
  d.covariance = f.covariance();
}
void to_f(const msg::TwistWithCovariance& d, gm::TwistWithCovariance_& f) {
  xyz_in(f.twist().linear(), d.twist.linear);
  xyz_in(f.twist().angular(), d.twist.angular);
  f.covariance(d.covariance);
}
void from_f(const gm::TwistWithCovariance_& f, msg::TwistWithCovariance& d) {
  xyz_out(f.twist().linear(), d.twist.linear);
  xyz_out(f.twist().angular(), d.twist.angular);
  d.covariance = f.covariance();
}

void to_f(const msg::Odometry& d, nm::Odometry_& f) {
  to_f(d.header, f.header());
  f.child_frame_id(d.child_frame_id);
  to_f(d.pose, f.pose());
  to_f(d.twist, f.twist());
}
void from_f(const nm::Odometry_& f, msg::Odometry& d) {
  from_f(f.header(), d.header);
  d.child_frame_id = f.child_frame_id();
  from_f(f.pose(), d.pose);
  from_f(f.twist(), d.twist);
}
void to_f(const msg::PoseWithCovarianceStamped& d, gm::PoseWithCovarianceStamped_& f) {
  to_f(d.header, f.header());
  to_f(d.pose, f.pose());
}
void from_f(const gm::PoseWithCovarianceStamped_& f, msg::PoseWithCovarianceStamped& d) {
  from_f(f.header(), d.header);
  from_f(f.pose(), d.pose);
}
void to_f(const msg::TransformStamped& d, gm::TransformStamped_& f) {
  to_f(d.header, f.header());
  f.child_frame_id(d.child_frame_id);
  xyz_in(f.transform().translation(), d.transform.translation);
  to_f(d.transform.rotation, f.transform().rotation());
}
void from_f(const gm::TransformStamped_& f, msg::TransformStamped& d) {
  from_f(f.header(), d.header);
  d.child_frame_id = f.child_frame_id();
  xyz_out(f.transform().translation(), d.transform.translation);
  from_f(f.transform().rotation(), d.transform.rotation);
}
void to_f(const msg::TFMessage& d, tm2::TFMessage_& f) {
  f.transforms().resize(d.transforms.size());
  for (size_t i = 0; i < d.transforms.size(); ++i) to_f(d.transforms[i], f.transforms()[i]);
}
void from_f(const tm2::TFMessage_& f, msg::TFMessage& d) {
  d.transforms.resize(f.transforms().size());
  for (size_t i = 0; i < d.transforms.size(); ++i) from_f(f.transforms()[i], d.transforms[i]);
}
void to_f(const msg::Imu& d, sen::Imu_& f) {
  to_f(d.header, f.header());
  to_f(d.orientation, f.orientation());
  f.orientation_covariance(d.orientation_covariance);
  xyz_in(f.angular_velocity(), d.angular_velocity);
  f.angular_velocity_covariance(d.angular_velocity_covariance);
  xyz_in(f.linear_acceleration(), d.linear_acceleration);
  f.linear_acceleration_covariance(d.linear_acceleration_covariance);
}
void from_f(const sen::Imu_& f, msg::Imu& d) {
  from_f(f.header(), d.header);
  from_f(f.orientation(), d.orientation);
  d.orientation_covariance = f.orientation_covariance();
  xyz_out(f.angular_velocity(), d.angular_velocity);
  d.angular_velocity_covariance = f.angular_velocity_covariance();
  xyz_out(f.linear_acceleration(), d.linear_acceleration);
  d.linear_acceleration_covariance = f.linear_acceleration_covariance();
}
void to_f(const msg::NavSatFix& d, sen::NavSatFix_& f) {
  to_f(d.header, f.header());
  f.status().status(d.status.status);
  f.status().service(d.status.service);
  f.latitude(d.latitude);
  f.longitude(d.longitude);
  f.altitude(d.altitude);
  f.position_covariance(d.position_covariance);
  f.position_covariance_type(d.position_covariance_type);
}
void from_f(const sen::NavSatFix_& f, msg::NavSatFix& d) {
  from_f(f.header(), d.header);
  d.status.status = f.status().status();
  d.status.service = f.status().service();
  d.latitude = f.latitude();
  d.longitude = f.longitude();
  d.altitude = f.altitude();
  d.position_covariance = f.position_covariance();
  d.position_covariance_type = f.position_covariance_type();
}
void to_f(const msg::LaserScan& d, sen::LaserScan_& f) {
  to_f(d.header, f.header());
  f.angle_min(d.angle_min);
  f.angle_max(d.angle_max);
  f.angle_increment(d.angle_increment);
  f.time_increment(d.time_increment);
  f.scan_time(d.scan_time);
  f.range_min(d.range_min);
  f.range_max(d.range_max);
  f.ranges(d.ranges);
  f.intensities(d.intensities);
}
void from_f(const sen::LaserScan_& f, msg::LaserScan& d) {
  from_f(f.header(), d.header);
  d.angle_min = f.angle_min();
  d.angle_max = f.angle_max();
  d.angle_increment = f.angle_increment();
  d.time_increment = f.time_increment();
  d.scan_time = f.scan_time();
  d.range_min = f.range_min();
  d.range_max = f.range_max();
  d.ranges = f.ranges();
  d.intensities = f.intensities();
}
void to_f(const msg::PointCloud2& d, sen::PointCloud2_& f) {
  to_f(d.header, f.header());
  f.height(d.height);
  f.width(d.width);
  f.fields().resize(d.fields.size());
  for (size_t i = 0; i < d.fields.size(); ++i) {
    f.fields()[i].name(d.fields[i].name);
    f.fields()[i].offset(d.fields[i].offset);
    f.fields()[i].datatype(d.fields[i].datatype);
    f.fields()[i].count(d.fields[i].count);
  }
  f.is_bigendian(d.is_bigendian);
  f.point_step(d.point_step);
  f.row_step(d.row_step);
  f.data(d.data);
  f.is_dense(d.is_dense);
}
void from_f(const sen::PointCloud2_& f, msg::PointCloud2& d) {
  from_f(f.header(), d.header);
  d.height = f.height();
  d.width = f.width();
  d.fields.resize(f.fields().size());
  for (size_t i = 0; i < d.fields.size(); ++i) {
    d.fields[i].name = f.fields()[i].name();
    d.fields[i].offset = f.fields()[i].offset();
    d.fields[i].datatype = f.fields()[i].datatype();
    d.fields[i].count = f.fields()[i].count();
  }
  d.is_bigendian = f.is_bigendian();
  d.point_step = f.point_step();
  d.row_step = f.row_step();
  d.data = f.data();
  d.is_dense = f.is_dense();
}
void to_f(const msg::DiagnosticArray& d, dm::DiagnosticArray_& f) {
  to_f(d.header, f.header());
  f.status().resize(d.status.size());
  for (size_t i = 0; i < d.status.size(); ++i) {
    auto& fs = f.status()[i];
    const auto& ds = d.status[i];
    fs.level(ds.level);
    fs.name(ds.name);
    fs.message(ds.message);
    fs.hardware_id(ds.hardware_id);
    fs.values().resize(ds.values.size());
    for (size_t k = 0; k < ds.values.size(); ++k) {
      fs.values()[k].key(ds.values[k].key);
      fs.values()[k].value(ds.values[k].value);
    }
  }
}
void from_f(const dm::DiagnosticArray_& f, msg::DiagnosticArray& d) {
  from_f(f.header(), d.header);
  d.status.resize(f.status().size());
  for (size_t i = 0; i < d.status.size(); ++i) {
    const auto& fs = f.status()[i];
    auto& ds = d.status[i];
    ds.level = fs.level();
    ds.name = fs.name();
    ds.message = fs.message();
    ds.hardware_id = fs.hardware_id();
    ds.values.resize(fs.values().size());
    for (size_t k = 0; k < ds.values.size(); ++k) {
      ds.values[k].key = fs.values()[k].key();
      ds.values[k].value = fs.values()[k].value();
    }
  }
}
void to_f(const msg::ScanFrame& d, pm::ScanFrame_& f) {
  to_f(d.header, f.header());
  f.lidar_id(d.lidar_id);
  f.scan_counter(d.scan_counter);
  f.telegram_counter(d.telegram_counter);
  f.start_angle_rad(d.start_angle_rad);
  f.angle_increment_rad(d.angle_increment_rad);
  f.beam_dt_s(d.beam_dt_s);
  f.scan_period_s(d.scan_period_s);
  f.range_min_m(d.range_min_m);
  f.range_max_m(d.range_max_m);
  f.echoes().resize(d.echoes.size());
  for (size_t i = 0; i < d.echoes.size(); ++i) {
    f.echoes()[i].ranges(d.echoes[i].ranges);
    f.echoes()[i].intensities(d.echoes[i].intensities);
  }
  f.device_ticks_start_us(d.device_ticks_start_us);
  f.device_ticks_tx_us(d.device_ticks_tx_us);
  f.flags(d.flags);
}
void from_f(const pm::ScanFrame_& f, msg::ScanFrame& d) {
  from_f(f.header(), d.header);
  d.lidar_id = f.lidar_id();
  d.scan_counter = f.scan_counter();
  d.telegram_counter = f.telegram_counter();
  d.start_angle_rad = f.start_angle_rad();
  d.angle_increment_rad = f.angle_increment_rad();
  d.beam_dt_s = f.beam_dt_s();
  d.scan_period_s = f.scan_period_s();
  d.range_min_m = f.range_min_m();
  d.range_max_m = f.range_max_m();
  d.echoes.resize(f.echoes().size());
  for (size_t i = 0; i < d.echoes.size(); ++i) {
    d.echoes[i].ranges = f.echoes()[i].ranges();
    d.echoes[i].intensities = f.echoes()[i].intensities();
  }
  d.device_ticks_start_us = f.device_ticks_start_us();
  d.device_ticks_tx_us = f.device_ticks_tx_us();
  d.flags = f.flags();
}
void to_f(const msg::TimeSyncStatus& d, pm::TimeSyncStatus_& f) {
  to_f(d.header, f.header());
  f.locked(d.locked);
  f.source(d.source);
  f.reason(d.reason);
  f.lidar_id(d.lidar_id);
  f.offset_s(d.offset_s);
  f.drift_ppm(d.drift_ppm);
  f.residual_rms_us(d.residual_rms_us);
  f.frames_ok(d.frames_ok);
  f.frames_lost(d.frames_lost);
  f.frames_duplicate(d.frames_duplicate);
  f.frames_out_of_order(d.frames_out_of_order);
  f.time_jumps(d.time_jumps);
  f.crc_errors(d.crc_errors);
  f.decode_errors(d.decode_errors);
}
void from_f(const pm::TimeSyncStatus_& f, msg::TimeSyncStatus& d) {
  from_f(f.header(), d.header);
  d.locked = f.locked();
  d.source = f.source();
  d.reason = f.reason();
  d.lidar_id = f.lidar_id();
  d.offset_s = f.offset_s();
  d.drift_ppm = f.drift_ppm();
  d.residual_rms_us = f.residual_rms_us();
  d.frames_ok = f.frames_ok();
  d.frames_lost = f.frames_lost();
  d.frames_duplicate = f.frames_duplicate();
  d.frames_out_of_order = f.frames_out_of_order();
  d.time_jumps = f.time_jumps();
  d.crc_errors = f.crc_errors();
  d.decode_errors = f.decode_errors();
}

template <class D>
struct Fa;
#define FA_TYPE(D, ns, name)                \
  template <>                               \
  struct Fa<msg::D> {                       \
    using F = ns::name##_;                  \
    using PubSub = ns::name##_PubSubType;   \
  };
FA_TYPE(ScanFrame, pm, ScanFrame)
FA_TYPE(TimeSyncStatus, pm, TimeSyncStatus)
FA_TYPE(LaserScan, sen, LaserScan)
FA_TYPE(PointCloud2, sen, PointCloud2)
FA_TYPE(NavSatFix, sen, NavSatFix)
FA_TYPE(Imu, sen, Imu)
FA_TYPE(Odometry, nm, Odometry)
FA_TYPE(PoseWithCovarianceStamped, gm, PoseWithCovarianceStamped)
FA_TYPE(TransformStamped, gm, TransformStamped)
FA_TYPE(TFMessage, tm2, TFMessage)
FA_TYPE(DiagnosticArray, dm, DiagnosticArray)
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
  q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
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
  FaWriter(std::shared_ptr<FaParticipant> keep, TypeId type, dds::DataWriter* w)
      : keep_(std::move(keep)), type_(type), writer_(w) {}
  ~FaWriter() override;
  Status write(const void* sample) override;
  Status write_now(const void* sample) {
    bool ok = with_type(type_, [&](auto tag) {
      using D = typename decltype(tag)::type;
      typename Fa<D>::F f;
      to_f(*static_cast<const D*>(sample), f);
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
  std::shared_ptr<FaParticipant> keep_;
  TypeId type_;
  dds::DataWriter* writer_;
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
          from_f(f, d);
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
    std::vector<FaSubscription*> subs;
    {
      std::lock_guard lk(mu_);
      if (down_) return;
      down_ = true;
      subs = subs_;
    }
    for (auto* s : subs) s->stop();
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
    if (down_) return;
    publisher_->delete_datawriter(w);
  }
  void delete_reader(FaSubscription* s) {
    s->stop();
    std::lock_guard lk(mu_);
    std::erase(subs_, s);
    if (down_ || s->reader() == nullptr) return;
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
    if (down_) return make_error("shut_down", "participant is shut down");
    if (auto st = ensure_pubsub(); !st.ok()) return st.error();
    auto t = topic(type, name);
    if (!t.ok()) return t.error();
    dds::DataWriterQos wq = publisher_->get_default_datawriter_qos();
    apply_common(wq, q);
    // A Cyclone reader acks a Fast writer only on its heartbeat: 3 s default is far too slow.
    wq.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 100'000'000);
    dds::DataWriter* w = publisher_->create_datawriter(t.value(), wq);
    if (w == nullptr) return make_error("writer_failed", "cannot create writer on '" + name + "'");
    auto self = std::static_pointer_cast<FaParticipant>(shared_from_this());
    return std::unique_ptr<WriterImpl>(std::make_unique<FaWriter>(self, type, w));
  }

  Result<std::unique_ptr<Subscription>> create_reader(TypeId type, const std::string& name,
                                                      const Qos& q,
                                                      detail::SampleCallback cb) override {
    std::lock_guard lk(mu_);
    if (down_) return make_error("shut_down", "participant is shut down");
    if (auto st = ensure_pubsub(); !st.ok()) return st.error();
    auto t = topic(type, name);
    if (!t.ok()) return t.error();
    dds::DataReaderQos rq = subscriber_->get_default_datareader_qos();
    apply_common(rq, q);
    auto self = std::static_pointer_cast<FaParticipant>(shared_from_this());
    auto sub = std::make_unique<FaSubscription>(self, type, std::move(cb));
    dds::DataReader* r = subscriber_->create_datareader(t.value(), rq, sub.get(),
                                                        dds::StatusMask::data_available());
    if (r == nullptr) return make_error("reader_failed", "cannot create reader on '" + name + "'");
    subs_.push_back(sub.get());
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
  std::mutex mu_;
  bool down_ = false;
  std::shared_mutex life_mu_;
  bool entities_gone_ = false;
  std::vector<FaSubscription*> subs_;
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
    to_f(*static_cast<const D*>(sample), f);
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
    from_f(f, *static_cast<D*>(sample));
    return Ok{};
  });
}

}  // namespace pitsense::bus::internal
