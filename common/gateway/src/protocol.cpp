#include "pitsense/gateway/protocol.hpp"

#include <algorithm>
#include <cstring>
#include <nlohmann/json.hpp>

namespace pitsense::gateway::ws {

using nlohmann::json;

std::string encode_server_info(const std::string& name,
                               const std::vector<std::string>& capabilities,
                               const std::map<std::string, std::string>& metadata,
                               const std::string& session_id) {
  json j = {{"op", "serverInfo"},           {"name", name},
            {"capabilities", capabilities}, {"supportedEncodings", json::array()},
            {"metadata", metadata},         {"sessionId", session_id}};
  return j.dump();
}

std::string encode_advertise(const std::vector<Channel>& channels) {
  json list = json::array();
  for (const auto& c : channels) {
    list.push_back({{"id", c.id},
                    {"topic", c.topic},
                    {"encoding", c.encoding},
                    {"schemaName", c.schema_name},
                    {"schema", c.schema},
                    {"schemaEncoding", c.schema_encoding}});
  }
  return json{{"op", "advertise"}, {"channels", list}}.dump();
}

std::string encode_unadvertise(const std::vector<uint32_t>& channel_ids) {
  return json{{"op", "unadvertise"}, {"channelIds", channel_ids}}.dump();
}

std::string encode_status(StatusLevel level, const std::string& message) {
  // json::dump with error_handler::replace: a message quoting a client's invalid UTF-8 is
  // still valid JSON.
  return json{{"op", "status"}, {"level", static_cast<int>(level)}, {"message", message}}.dump(
      -1, ' ', false, json::error_handler_t::replace);
}

std::array<uint8_t, kMessageDataHeaderBytes> encode_message_data_header(uint32_t subscription_id,
                                                                        uint64_t timestamp_ns) {
  std::array<uint8_t, kMessageDataHeaderBytes> h{};
  h[0] = kOpMessageData;
  for (int i = 0; i < 4; ++i) h[1 + i] = static_cast<uint8_t>(subscription_id >> (8 * i));
  for (int i = 0; i < 8; ++i) h[5 + i] = static_cast<uint8_t>(timestamp_ns >> (8 * i));
  return h;
}

std::vector<uint8_t> encode_message_data(uint32_t subscription_id, uint64_t timestamp_ns,
                                         std::span<const uint8_t> payload) {
  const auto h = encode_message_data_header(subscription_id, timestamp_ns);
  std::vector<uint8_t> out(h.size() + payload.size());
  std::memcpy(out.data(), h.data(), h.size());
  if (!payload.empty()) std::memcpy(out.data() + h.size(), payload.data(), payload.size());
  return out;
}

Result<MessageData> decode_message_data(std::span<const uint8_t> f) {
  if (f.size() < kMessageDataHeaderBytes) {
    return make_error("truncated",
                      "message data frame of " + std::to_string(f.size()) + " bytes, header is 13",
                      "offset " + std::to_string(f.size()));
  }
  if (f[0] != kOpMessageData) {
    return make_error("bad_opcode", "opcode " + std::to_string(f[0]) + ", expected 1", "offset 0");
  }
  MessageData m;
  for (int i = 0; i < 4; ++i) m.subscription_id |= uint32_t{f[1 + i]} << (8 * i);
  for (int i = 0; i < 8; ++i) m.timestamp_ns |= uint64_t{f[5 + i]} << (8 * i);
  m.payload = f.subspan(kMessageDataHeaderBytes);
  return m;
}

namespace {

// Ops of foxglove.websocket.v1 a client may send that this server does not offer.
constexpr std::array<std::string_view, 11> kKnownUnsupported = {"advertise",
                                                                "unadvertise",
                                                                "getParameters",
                                                                "setParameters",
                                                                "subscribeParameterUpdates",
                                                                "unsubscribeParameterUpdates",
                                                                "subscribeConnectionGraph",
                                                                "unsubscribeConnectionGraph",
                                                                "fetchAsset",
                                                                "callService",
                                                                "serviceCallRequest"};

Result<uint32_t> get_u32(const json& obj, const char* key) {
  auto it = obj.find(key);
  if (it == obj.end() || !it->is_number_integer() || it->get<int64_t>() < 0 ||
      it->get<int64_t>() > 0xFFFFFFFFll) {
    return make_error("bad_field", std::string("'") + key + "' must be an integer in 0..2^32-1");
  }
  return static_cast<uint32_t>(it->get<int64_t>());
}

}  // namespace

Result<ClientMessage> decode_client_text(std::string_view text) {
  json j = json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return make_error("bad_json", "text frame is not JSON");
  if (!j.is_object()) return make_error("not_an_object", "text frame is not a JSON object");
  auto op_it = j.find("op");
  if (op_it == j.end() || !op_it->is_string()) {
    return make_error("missing_op", "no string field 'op'");
  }
  const std::string op = op_it->get<std::string>();
  if (op == "subscribe") {
    auto s = j.find("subscriptions");
    if (s == j.end() || !s->is_array()) {
      return make_error("bad_field", "'subscriptions' must be an array");
    }
    Subscribe out;
    for (const auto& e : *s) {
      if (!e.is_object()) return make_error("bad_field", "'subscriptions' entries must be objects");
      auto id = get_u32(e, "id");
      if (!id.ok()) return id.error();
      auto ch = get_u32(e, "channelId");
      if (!ch.ok()) return ch.error();
      out.subscriptions.emplace_back(id.value(), ch.value());
    }
    return ClientMessage{out};
  }
  if (op == "unsubscribe") {
    auto s = j.find("subscriptionIds");
    if (s == j.end() || !s->is_array()) {
      return make_error("bad_field", "'subscriptionIds' must be an array");
    }
    Unsubscribe out;
    for (const auto& e : *s) {
      if (!e.is_number_integer() || e.get<int64_t>() < 0 || e.get<int64_t>() > 0xFFFFFFFFll) {
        return make_error("bad_field", "'subscriptionIds' entries must be integers in 0..2^32-1");
      }
      out.subscription_ids.push_back(static_cast<uint32_t>(e.get<int64_t>()));
    }
    return ClientMessage{out};
  }
  if (std::find(kKnownUnsupported.begin(), kKnownUnsupported.end(), op) !=
      kKnownUnsupported.end()) {
    return ClientMessage{Unsupported{op}};
  }
  return make_error("unknown_op", "unknown op '" + op.substr(0, 64) + "'");
}

std::vector<std::string> Subscriptions::apply(const Subscribe& s,
                                              const std::vector<uint32_t>& channel_ids) {
  std::vector<std::string> warnings;
  for (const auto& [id, ch] : s.subscriptions) {
    if (std::find(channel_ids.begin(), channel_ids.end(), ch) == channel_ids.end()) {
      warnings.push_back("subscription " + std::to_string(id) + ": unknown channel " +
                         std::to_string(ch));
      continue;
    }
    if (by_id_.count(id) != 0) {
      warnings.push_back("subscription " + std::to_string(id) + ": id already in use");
      continue;
    }
    by_id_[id] = ch;
  }
  return warnings;
}

std::vector<std::string> Subscriptions::apply(const Unsubscribe& u) {
  std::vector<std::string> warnings;
  for (uint32_t id : u.subscription_ids) {
    if (by_id_.erase(id) == 0) {
      warnings.push_back("unsubscribe: unknown subscription " + std::to_string(id));
    }
  }
  return warnings;
}

std::optional<uint32_t> Subscriptions::channel_of(uint32_t subscription_id) const {
  auto it = by_id_.find(subscription_id);
  if (it == by_id_.end()) return std::nullopt;
  return it->second;
}

std::vector<uint32_t> Subscriptions::for_channel(uint32_t channel_id) const {
  std::vector<uint32_t> out;
  for (const auto& [id, ch] : by_id_) {
    if (ch == channel_id) out.push_back(id);
  }
  return out;
}

}  // namespace pitsense::gateway::ws
