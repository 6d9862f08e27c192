// OVERVIEW
// ROS 2 message definitions (.msg text) of every type pitsense puts on the bus, and the
// `ros2msg` schema text of the MCAP ros2 profile: the type's own definition, then each
// dependency once as "\n" + 80 '=' + "\nMSG: pkg/Name\n" + its definition, in the order ROS 2's
// recorder emits them (depth first, pre-order, each type's dependencies sorted by "pkg/Name").
// The definitions carry the fields, defaults and constants without the upstream comments.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace pitsense::mcap {

/// "pkg/msg/Name" -> its .msg text, or nullopt for a type not in the table.
std::optional<std::string> ros2_msg_definition(const std::string& type);
/// The ros2msg schema text of "pkg/msg/Name" with its dependencies, or nullopt.
std::optional<std::string> ros2msg_schema(const std::string& type);
/// The non-primitive field types of a .msg text, as "pkg/msg/Name" (own package = `package`).
std::vector<std::string> ros2_msg_dependencies(const std::string& msg_text,
                                               const std::string& package);
/// Every type in the table.
std::vector<std::string> ros2_known_types();

}  // namespace pitsense::mcap
