#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "pitsense/gateway/protocol.hpp"

using namespace pitsense::gateway::ws;
using nlohmann::json;

TEST(WsProtocol, MessageDataHeaderIsOpcodeThenLittleEndianIdAndTimestamp) {
  const auto h = encode_message_data_header(0x04030201u, 0x0807060504030201ull);
  const std::array<uint8_t, 13> want = {0x01, 0x01, 0x02, 0x03, 0x04, 0x01, 0x02,
                                        0x03, 0x04, 0x05, 0x06, 0x07, 0x08};
  EXPECT_EQ(h, want);
  const uint8_t payload[] = {0xDE, 0xAD};
  const auto f = encode_message_data(7, 1'700'000'000'000'000'123ull, payload);
  ASSERT_EQ(f.size(), 15u);
  EXPECT_EQ(f[13], 0xDE);
  auto d = decode_message_data(f);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->subscription_id, 7u);
  EXPECT_EQ(d->timestamp_ns, 1'700'000'000'000'000'123ull);
  ASSERT_EQ(d->payload.size(), 2u);
  EXPECT_EQ(d->payload[1], 0xAD);
}

TEST(WsProtocol, DecodeMessageDataRejectsShortAndWrongOpcode) {
  const std::vector<uint8_t> shortf(12, 1);
  EXPECT_EQ(decode_message_data(shortf).error().code, "truncated");
  std::vector<uint8_t> f(13, 0);
  f[0] = 2;
  EXPECT_EQ(decode_message_data(f).error().code, "bad_opcode");
}

TEST(WsProtocol, ServerInfoAdvertiseUnadvertiseAndStatusAreTheSpecsJson) {
  const json si = json::parse(encode_server_info("pitsense-gateway", {}, {{"k", "v"}}, "s1"));
  EXPECT_EQ(si["op"], "serverInfo");
  EXPECT_EQ(si["name"], "pitsense-gateway");
  EXPECT_TRUE(si["capabilities"].is_array());
  EXPECT_EQ(si["metadata"]["k"], "v");
  EXPECT_EQ(si["sessionId"], "s1");
  Channel c;
  c.id = 3;
  c.topic = "/pitsense/cloud/conditioned";
  c.schema_name = "foxglove.PointCloud";
  c.schema = "AAAA";
  const json ad = json::parse(encode_advertise({c}));
  EXPECT_EQ(ad["op"], "advertise");
  ASSERT_EQ(ad["channels"].size(), 1u);
  EXPECT_EQ(ad["channels"][0]["id"], 3);
  EXPECT_EQ(ad["channels"][0]["topic"], "/pitsense/cloud/conditioned");
  EXPECT_EQ(ad["channels"][0]["encoding"], "protobuf");
  EXPECT_EQ(ad["channels"][0]["schemaName"], "foxglove.PointCloud");
  EXPECT_EQ(ad["channels"][0]["schema"], "AAAA");
  EXPECT_EQ(ad["channels"][0]["schemaEncoding"], "protobuf");
  EXPECT_EQ(encode_unadvertise({1, 2}), R"({"channelIds":[1,2],"op":"unadvertise"})");
  const json st = json::parse(encode_status(StatusLevel::kWarning, "bad \xff byte"));
  EXPECT_EQ(st["level"], 1);
  EXPECT_EQ(st["op"], "status");
}

TEST(WsProtocol, DecodesSubscribeAndUnsubscribe) {
  auto s = decode_client_text(
      R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":3},{"id":9,"channelId":1}]})");
  ASSERT_TRUE(s.ok());
  const auto& sub = std::get<Subscribe>(s.value());
  ASSERT_EQ(sub.subscriptions.size(), 2u);
  EXPECT_EQ(sub.subscriptions[1], (std::pair<uint32_t, uint32_t>{9, 1}));
  auto u = decode_client_text(R"({"op":"unsubscribe","subscriptionIds":[0,9]})");
  ASSERT_TRUE(u.ok());
  EXPECT_EQ(std::get<Unsubscribe>(u.value()).subscription_ids, (std::vector<uint32_t>{0, 9}));
  auto p = decode_client_text(R"({"op":"getParameters","parameterNames":[]})");
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(std::get<Unsupported>(p.value()).op, "getParameters");
}

TEST(WsProtocol, ClassifiesGarbage) {
  EXPECT_EQ(decode_client_text("hello").error().code, "bad_json");
  EXPECT_EQ(decode_client_text("{\"op\":").error().code, "bad_json");
  EXPECT_EQ(decode_client_text("[1,2]").error().code, "not_an_object");
  EXPECT_EQ(decode_client_text("{}").error().code, "missing_op");
  EXPECT_EQ(decode_client_text(R"({"op":5})").error().code, "missing_op");
  EXPECT_EQ(decode_client_text(R"({"op":"explode"})").error().code, "unknown_op");
  EXPECT_EQ(decode_client_text(R"({"op":"subscribe"})").error().code, "bad_field");
  EXPECT_EQ(decode_client_text(R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":1}]})")
                .error()
                .code,
            "bad_field");
  EXPECT_EQ(
      decode_client_text(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":4294967296}]})")
          .error()
          .code,
      "bad_field");
  EXPECT_EQ(decode_client_text(R"({"op":"subscribe","subscriptions":[{"id":1.5,"channelId":1}]})")
                .error()
                .code,
            "bad_field");
  EXPECT_EQ(decode_client_text(R"({"op":"unsubscribe","subscriptionIds":["a"]})").error().code,
            "bad_field");
}

TEST(WsProtocol, SubscriptionsApplyValidEntriesAndWarnOnTheRest) {
  Subscriptions subs;
  const std::vector<uint32_t> channels = {1, 2, 3};
  auto w = subs.apply(Subscribe{{{0, 1}, {1, 1}, {2, 7}, {0, 2}}}, channels);
  ASSERT_EQ(w.size(), 2u);  // channel 7 unknown, id 0 in use
  EXPECT_NE(w[0].find("unknown channel 7"), std::string::npos);
  EXPECT_NE(w[1].find("already in use"), std::string::npos);
  EXPECT_EQ(subs.for_channel(1), (std::vector<uint32_t>{0, 1}));
  EXPECT_TRUE(subs.for_channel(2).empty());
  EXPECT_EQ(subs.channel_of(1), std::optional<uint32_t>(1));
  EXPECT_EQ(subs.channel_of(2), std::nullopt);
  w = subs.apply(Unsubscribe{{1, 5}});
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(subs.for_channel(1), (std::vector<uint32_t>{0}));
  EXPECT_EQ(subs.size(), 1u);
}
