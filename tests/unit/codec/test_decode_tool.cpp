// Runs build/bin/pitsense-decode on real fixtures and corrupted copies.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pitsense/codec/sync.hpp"

using nlohmann::json;

namespace {

struct Run {
  int rc = -1;
  std::vector<json> records;
  json summary;
};

Run run(const std::string& args) {
  Run r;
  const std::string cmd = std::string(PITSENSE_BIN_DIR) + "/pitsense-decode " + args + " 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::string out;
  char buf[65536];
  for (std::size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
  const int status = pclose(p);
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::size_t b = 0;
  while (b < out.size()) {
    std::size_t e = out.find('\n', b);
    if (e == std::string::npos) e = out.size();
    auto j = json::parse(out.substr(b, e - b), nullptr, false);
    if (!j.is_discarded()) {
      if (j.contains("summary")) r.summary = j["summary"];
      else r.records.push_back(j);
    }
    b = e + 1;
  }
  return r;
}

std::string fx(const std::string& rel) { return std::string(PITSENSE_FIXTURES_DIR) + "/" + rel; }

std::string temp_copy(const std::string& src, const std::string& name, std::size_t flip_at) {
  std::ifstream in(src, std::ios::binary);
  std::string d((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (flip_at < d.size()) d[flip_at] = static_cast<char>(d[flip_at] ^ 0x5A);
  const std::string path = std::string(PITSENSE_BIN_DIR) + "/../" + name;
  std::ofstream(path, std::ios::binary) << d;
  return path;
}

}  // namespace

TEST(CodecDecodeTool, PrintsEveryTelegramOfTheLms511Recording) {
  auto r = run("cola " + fx("sick/20210302_lms511.tcp.bin") + " --no-values");
  EXPECT_EQ(r.rc, 0);
  EXPECT_EQ(r.records.size(), 228u);
  EXPECT_EQ(r.summary["good"].get<int>(), 228);
  EXPECT_EQ(r.summary["good_by_kind"]["LMDscandata"].get<int>(), 174);
  EXPECT_EQ(r.summary["bad"].get<int>(), 0);
  const auto& first = *std::find_if(r.records.begin(), r.records.end(),
                                    [](const json& j) { return j["kind"] == "LMDscandata"; });
  EXPECT_EQ(first["offset"].get<int>(), 1961);
  EXPECT_EQ(first["telegram_counter"].get<int>(), 54098);
  EXPECT_EQ(first["channels"][0]["count"].get<int>(), 1141);
}

TEST(CodecDecodeTool, ReportsABadTelegramWithItsOffsetAndGoesOn) {
  // Corrupt a byte inside the first LMDscandata (offset 1961, 3553 bytes).
  const auto path = temp_copy(fx("sick/20210302_lms511.tcp.bin"), "codec_corrupt.bin", 1961 + 500);
  auto r = run("cola " + path + " --no-values");
  EXPECT_EQ(r.rc, 1);
  ASSERT_FALSE(r.records.empty());
  bool found = false;
  for (const auto& j : r.records) {
    if (j.contains("error") && j["error"] == "bad_checksum") {
      EXPECT_EQ(j["offset"].get<int>(), 1961);
      found = true;
      break;
    }
  }
  EXPECT_TRUE(found);
  EXPECT_EQ(r.summary["good_by_kind"]["LMDscandata"].get<int>(), 173);
  EXPECT_GE(r.summary["bad"].get<int>(), 1);
}

TEST(CodecDecodeTool, DecodesNmeaLogsWithTimesAndCountsUnsupportedSentences) {
  auto r = run("nmea " + fx("nmea/nmea-rtk.log") + " --reference-year 2026");
  EXPECT_EQ(r.rc, 0);
  EXPECT_EQ(r.summary["good_by_kind"]["GGA"].get<int>() + r.summary["good_by_kind"]["RMC"].get<int>(), 244);
  bool timed = false;
  for (const auto& j : r.records) {
    if (j["kind"] == "RMC" && j.contains("utc")) {
      EXPECT_EQ(j["utc"].get<std::string>().substr(0, 10), "2020-03-18");
      timed = true;
    }
  }
  EXPECT_TRUE(timed);
  auto s = run("nmea " + fx("nmea/skytraq-PX1172RH_DS.log"));
  EXPECT_EQ(s.rc, 0);
  EXPECT_GE(s.summary["good_by_kind"]["unsupported:PSTI"].get<int>(), 1);
}

TEST(CodecDecodeTool, ReportsABadNmeaChecksumAtItsByte) {
  const auto path = temp_copy(fx("nmea/hemi.log"), "codec_hemi_corrupt.log", 1000);
  auto r = run("nmea " + path);
  EXPECT_EQ(r.rc, 1);
  EXPECT_GE(r.summary["bad"].get<int>(), 1);
}

TEST(CodecDecodeTool, DecodesSyncFramesAndTheirPayload) {
  std::ifstream in(fx("sick/20210302_lms511.tcp.bin"), std::ios::binary);
  std::string d((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  pitsense::codec::sync::Frame f;
  f.lidar_index = 1;
  f.sequence = 7;
  f.utc_ns = 1'765'000'000'000'000'000;
  f.payload.assign(d.begin() + 1961, d.begin() + 1961 + 3553);
  auto enc = pitsense::codec::sync::encode(f);
  ASSERT_TRUE(enc.ok());
  std::string bytes(enc->begin(), enc->end());
  bytes += "junk";
  bytes += std::string(enc->begin(), enc->end());
  const std::string path = std::string(PITSENSE_BIN_DIR) + "/../codec_sync.bin";
  std::ofstream(path, std::ios::binary) << bytes;
  auto r = run("sync " + path + " --no-values");
  EXPECT_EQ(r.rc, 1);  // the junk
  EXPECT_EQ(r.summary["good_by_kind"]["sync"].get<int>(), 2);
  ASSERT_GE(r.records.size(), 3u);
  EXPECT_EQ(r.records[0]["payload"]["telegram_counter"].get<int>(), 54098);
  EXPECT_EQ(r.records[1]["error"], "garbage");
  EXPECT_EQ(r.records[1]["offset"].get<std::size_t>(), enc->size());
}

TEST(CodecDecodeTool, RejectsBadUsage) {
  EXPECT_EQ(run("").rc, 2);
  EXPECT_EQ(run("xml -").rc, 2);
  EXPECT_EQ(run("cola /nonexistent/file").rc, 2);
}
