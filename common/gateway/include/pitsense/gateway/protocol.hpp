// OVERVIEW
// The Foxglove WebSocket protocol, subprotocol "foxglove.websocket.v1"
// (github.com/foxglove/ws-protocol), as pure encode/decode functions, and the per-client
// subscription state. The server side of the parts the gateway speaks:
//   server -> client, text (JSON): serverInfo, advertise, unadvertise, status
//   server -> client, binary: opcode 0x01 Message Data =
//       u8 0x01 | u32 subscription id (LE) | u64 timestamp [ns] (LE) | payload
//   client -> server, text (JSON): subscribe {subscriptions: [{id, channelId}]},
//                                  unsubscribe {subscriptionIds: [...]}
// Every channel carries protobuf; the advertise's schema is the base64 of a serialized
// google.protobuf.FileDescriptorSet (foxglove.hpp), schemaEncoding "protobuf".
// What a client may send is classified so that the server can act on it: a request it
// understands, a known op it does not support (answered with a status warning), or garbage
// (not JSON, no "op", an unknown op, wrong field types): the server disconnects and counts it.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "pitsense/core/result.hpp"

namespace pitsense::gateway::ws {

inline constexpr std::string_view kSubprotocol = "foxglove.websocket.v1";
inline constexpr uint8_t kOpMessageData = 0x01;
inline constexpr size_t kMessageDataHeaderBytes = 13;

struct Channel {
  uint32_t id = 0;
  std::string topic;
  std::string encoding = "protobuf";
  std::string schema_name;  // "foxglove.PointCloud"
  std::string schema;       // base64 FileDescriptorSet
  std::string schema_encoding = "protobuf";
};

enum class StatusLevel : uint8_t { kInfo = 0, kWarning = 1, kError = 2 };

[[nodiscard]] std::string encode_server_info(const std::string& name,
                                             const std::vector<std::string>& capabilities,
                                             const std::map<std::string, std::string>& metadata,
                                             const std::string& session_id);
[[nodiscard]] std::string encode_advertise(const std::vector<Channel>& channels);
[[nodiscard]] std::string encode_unadvertise(const std::vector<uint32_t>& channel_ids);
[[nodiscard]] std::string encode_status(StatusLevel level, const std::string& message);

/// The 13 bytes in front of a Message Data payload (one per client: the subscription id
/// differs, the payload is shared).
[[nodiscard]] std::array<uint8_t, kMessageDataHeaderBytes> encode_message_data_header(
    uint32_t subscription_id, uint64_t timestamp_ns);
[[nodiscard]] std::vector<uint8_t> encode_message_data(uint32_t subscription_id,
                                                       uint64_t timestamp_ns,
                                                       std::span<const uint8_t> payload);
struct MessageData {
  uint32_t subscription_id = 0;
  uint64_t timestamp_ns = 0;
  std::span<const uint8_t> payload;  // points into the decoded buffer
};
/// Errors: "truncated" (< 13 bytes), "bad_opcode".
[[nodiscard]] Result<MessageData> decode_message_data(std::span<const uint8_t> frame);

struct Subscribe {
  std::vector<std::pair<uint32_t, uint32_t>> subscriptions;  // (subscription id, channel id)
};
struct Unsubscribe {
  std::vector<uint32_t> subscription_ids;
};
/// A known op of the protocol that this server does not offer (advertise, getParameters, ...).
struct Unsupported {
  std::string op;
};
using ClientMessage = std::variant<Subscribe, Unsubscribe, Unsupported>;

/// A text frame from a client. Errors (garbage: disconnect): "bad_json", "not_an_object",
/// "missing_op", "unknown_op", "bad_field" (message names the field).
[[nodiscard]] Result<ClientMessage> decode_client_text(std::string_view text);

/// One client's subscriptions. Pure bookkeeping: apply() returns the status warnings to send
/// back (unknown channel, subscription id in use, unknown subscription id); valid entries of
/// the same request still take effect, as the protocol asks.
class Subscriptions {
 public:
  [[nodiscard]] std::vector<std::string> apply(const Subscribe& s,
                                               const std::vector<uint32_t>& channel_ids);
  [[nodiscard]] std::vector<std::string> apply(const Unsubscribe& u);
  /// The subscription ids (ascending) this client holds on a channel.
  [[nodiscard]] std::vector<uint32_t> for_channel(uint32_t channel_id) const;
  [[nodiscard]] size_t size() const { return by_id_.size(); }
  /// The channel a subscription id is on, if the client holds it.
  [[nodiscard]] std::optional<uint32_t> channel_of(uint32_t subscription_id) const;

 private:
  std::map<uint32_t, uint32_t> by_id_;  // subscription id -> channel id
};

}  // namespace pitsense::gateway::ws
