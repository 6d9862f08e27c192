#include "topics.hpp"

#include <type_traits>

#include "pitsense/gateway/foxglove.hpp"

namespace pitsense::record {

namespace {
template <class F>
Result<bool> with_msg_type(const std::string& t, F&& f) {
  if (t == "pitsense_msgs/msg/ScanFrame") return f(static_cast<msg::ScanFrame*>(nullptr));
  if (t == "pitsense_msgs/msg/TimeSyncStatus") return f(static_cast<msg::TimeSyncStatus*>(nullptr));
  if (t == "sensor_msgs/msg/LaserScan") return f(static_cast<msg::LaserScan*>(nullptr));
  if (t == "sensor_msgs/msg/PointCloud2") return f(static_cast<msg::PointCloud2*>(nullptr));
  if (t == "sensor_msgs/msg/NavSatFix") return f(static_cast<msg::NavSatFix*>(nullptr));
  if (t == "sensor_msgs/msg/Imu") return f(static_cast<msg::Imu*>(nullptr));
  if (t == "nav_msgs/msg/Odometry") return f(static_cast<msg::Odometry*>(nullptr));
  if (t == "geometry_msgs/msg/PoseWithCovarianceStamped")
    return f(static_cast<msg::PoseWithCovarianceStamped*>(nullptr));
  if (t == "geometry_msgs/msg/TransformStamped")
    return f(static_cast<msg::TransformStamped*>(nullptr));
  if (t == "tf2_msgs/msg/TFMessage") return f(static_cast<msg::TFMessage*>(nullptr));
  if (t == "diagnostic_msgs/msg/DiagnosticArray")
    return f(static_cast<msg::DiagnosticArray*>(nullptr));
  return make_error("unsupported_type", "ROS 2 type '" + t + "' is not a pitsense bus type");
}

template <class T>
class TypedCdrPublisher : public CdrPublisher {
 public:
  TypedCdrPublisher(std::unique_ptr<bus::Publisher<T>> p, bus::Vendor v)
      : p_(std::move(p)), v_(v) {}
  Status publish(std::span<const uint8_t> cdr) override {
    auto s = bus::deserialize<T>(v_, cdr);
    if (!s.ok()) return s.error();
    return p_->publish(s.value());
  }
  int matched_readers() const override { return p_->matched_readers(); }

 private:
  std::unique_ptr<bus::Publisher<T>> p_;
  bus::Vendor v_;
};
}  // namespace

std::vector<Topic> pitsense_topics(const std::vector<bus::Names>& machines,
                                   const std::vector<std::string>& lidar_ids) {
  std::vector<Topic> out;
  bool first = true;
  for (const auto& m : machines) {
    for (const auto& t : bus::machine_topics(m, lidar_ids, first)) {
      out.push_back({t.name, std::string(t.spec->ros_type), t.spec->qos});
    }
    first = false;
  }
  return out;
}

bus::Qos qos_for(const std::string& topic, const std::string& t) {
  if (auto m = bus::match_topic(topic); m && bus::topic_spec(m->id).ros_type == t) {
    return bus::topic_spec(m->id).qos;
  }
  // A topic outside the table: by type, as tf2 and the services would publish it.
  if (t == "tf2_msgs/msg/TFMessage") return bus::qos::stream(100);
  if (t == "pitsense_msgs/msg/TimeSyncStatus") return bus::qos::state();
  if (t == "sensor_msgs/msg/PointCloud2") return bus::qos::cloud(4);
  if (t == "sensor_msgs/msg/LaserScan") return bus::qos::sensor();
  if (t == "nav_msgs/msg/Odometry") return bus::qos::stream(200);
  return bus::qos::stream(50);
}

bool supported_type(const std::string& t) {
  return with_msg_type(t, [](auto*) -> Result<bool> { return true; }).ok();
}

Result<std::unique_ptr<bus::Subscription>> subscribe_cdr(
    bus::Participant& p, const Topic& topic,
    std::function<void(Result<std::vector<uint8_t>>)> on_sample) {
  std::unique_ptr<bus::Subscription> sub;
  const bus::Vendor v = p.vendor();
  auto r = with_msg_type(topic.ros_type, [&](auto* tag) -> Result<bool> {
    using T = std::remove_pointer_t<decltype(tag)>;
    auto s = p.subscribe<T>(topic.name, topic.qos, [v, on_sample](const T& sample) {
      on_sample(bus::serialize(v, sample));
    });
    if (!s.ok()) return s.error();
    sub = std::move(s.value());
    return true;
  });
  if (!r.ok()) return r.error();
  return sub;
}

Result<std::unique_ptr<bus::Subscription>> subscribe_protobuf(
    bus::Participant& p, const Topic& topic,
    std::function<void(Result<std::vector<std::string>>)> on_sample) {
  if (!gateway::schema_for_ros_type(topic.ros_type)) {
    return make_error("no_foxglove_schema", topic.ros_type + " has no Foxglove schema", topic.name);
  }
  if (topic.ros_type == "sensor_msgs/msg/PointCloud2") {
    return make_error("cloud_on_bus_thread",
                      "clouds are converted off the bus thread (RecordNode), not in a callback", topic.name);
  }
  std::unique_ptr<bus::Subscription> sub;
  auto r = with_msg_type(topic.ros_type, [&](auto* tag) -> Result<bool> {
    using T = std::remove_pointer_t<decltype(tag)>;
    auto s = p.subscribe<T>(topic.name, topic.qos, [on_sample](const T& m) {
      if constexpr (std::is_same_v<T, msg::Odometry>) {
        on_sample(std::vector<std::string>{gateway::encode_pose_in_frame(m)});
      } else if constexpr (std::is_same_v<T, msg::TFMessage>) {
        on_sample(std::vector<std::string>{gateway::encode_frame_transforms(m)});
      } else if constexpr (std::is_same_v<T, msg::NavSatFix>) {
        on_sample(std::vector<std::string>{gateway::encode_location_fix(m)});
      } else if constexpr (std::is_same_v<T, msg::LaserScan>) {
        on_sample(std::vector<std::string>{gateway::encode_laser_scan(m)});
      } else if constexpr (std::is_same_v<T, msg::DiagnosticArray>) {
        on_sample(gateway::encode_status(m));
      } else if constexpr (std::is_same_v<T, msg::TimeSyncStatus>) {
        on_sample(std::vector<std::string>{gateway::encode_status(m)});
      } else {
        on_sample(make_error("no_foxglove_schema", "no Foxglove conversion"));
      }
    });
    if (!s.ok()) return s.error();
    sub = std::move(s.value());
    return true;
  });
  if (!r.ok()) return r.error();
  return sub;
}

Result<std::unique_ptr<CdrPublisher>> advertise_cdr(bus::Participant& p, const Topic& topic) {
  std::unique_ptr<CdrPublisher> pub;
  const bus::Vendor v = p.vendor();
  auto r = with_msg_type(topic.ros_type, [&](auto* tag) -> Result<bool> {
    using T = std::remove_pointer_t<decltype(tag)>;
    auto w = p.advertise<T>(topic.name, topic.qos);
    if (!w.ok()) return w.error();
    pub = std::make_unique<TypedCdrPublisher<T>>(std::move(w.value()), v);
    return true;
  });
  if (!r.ok()) return r.error();
  return pub;
}

}  // namespace pitsense::record
