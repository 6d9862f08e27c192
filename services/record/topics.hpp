// The pitsense topics that pitsense-record writes and pitsense-replay publishes: name, ROS 2
// type and the QoS of their publishers (so a recorder's reader matches the writer exactly and a
// replay's writer matches the services' readers), plus the typed bus calls per ROS 2 type.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "pitsense/bus/bus.hpp"
#include "pitsense/bus/topics.hpp"

namespace pitsense::record {

struct Topic {
  std::string name;      // "/pitsense/pose", "/shovel_07/pitsense/pose"
  std::string ros_type;  // "nav_msgs/msg/Odometry"
  bus::Qos qos;
};

/// Every topic the pitsense services of these machines publish (the topic table,
/// bus/topics.hpp), for the given LiDAR ids; the shared /tf and /tf_static once.
std::vector<Topic> pitsense_topics(const std::vector<bus::Names>& machines,
                                   const std::vector<std::string>& lidar_ids);
/// The QoS the services publish `topic` of `ros_type` with (the topic table for a name of it,
/// whatever its machine; by type otherwise).
bus::Qos qos_for(const std::string& topic, const std::string& ros_type);
/// True when pitsense can carry `ros_type` (a bus type with a ros2msg schema).
bool supported_type(const std::string& ros_type);

/// Subscribes `topic`; every sample arrives as its CDR (the vendor's serialization), or as the
/// error that kept it from being serialized.
Result<std::unique_ptr<bus::Subscription>> subscribe_cdr(
    bus::Participant& p, const Topic& topic,
    std::function<void(Result<std::vector<uint8_t>> cdr)> on_sample);

/// Subscribes `topic`; every sample arrives as its Foxglove protobuf serialization
/// (gateway::schema_for_ros_type; a DiagnosticArray gives one pitsense.Status per status), or
/// as the error that kept it from being converted. An error for a type without a Foxglove schema
/// and for PointCloud2: converting a cloud takes long enough to hold up the participant's other
/// readers, so the caller subscribes clouds itself and converts them on its own thread.
Result<std::unique_ptr<bus::Subscription>> subscribe_protobuf(
    bus::Participant& p, const Topic& topic,
    std::function<void(Result<std::vector<std::string>> messages)> on_sample);

/// A publisher that takes CDR: deserializes (validating) and publishes.
class CdrPublisher {
 public:
  virtual ~CdrPublisher() = default;
  virtual Status publish(std::span<const uint8_t> cdr) = 0;
  virtual int matched_readers() const = 0;
};
Result<std::unique_ptr<CdrPublisher>> advertise_cdr(bus::Participant& p, const Topic& topic);

}  // namespace pitsense::record
