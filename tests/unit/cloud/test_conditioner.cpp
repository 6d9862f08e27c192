// The conditioner node's middleware-free core: config validation, stage statistics in
// diagnostics, malformed clouds rejected and counted.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <string>

#include "conditioner_node.hpp"
#include "pitsense/cloud/pointcloud2.hpp"
#include "synthetic.hpp"

namespace pc = pitsense::cloud;
namespace cn = pitsense::conditioner;

namespace {
cn::NodeConfig shipped() {
  auto c = cn::load_config(std::string(PITSENSE_SOURCE_DIR) + "/deploy/config/conditioner.yaml");
  EXPECT_TRUE(c.ok()) << (c.ok() ? "" : c.error().message);
  return c.ok() ? c.value() : cn::NodeConfig{};
}
std::string value(const pitsense::msg::DiagnosticArray& a, const std::string& key) {
  for (const auto& kv : a.status.at(0).values)
    if (kv.key == key) return kv.value;
  return "<absent>";
}
}  // namespace

TEST(CloudConditioner, BadConfigErrorsNameFileKeyAndReason) {
  // Topic names come from the topic table (bus/topics.hpp), not from the file.
  auto doc = pitsense::config::load_string("topics: {input: /i, output: /o, diagnostics: /d}\n"
                                           "diagnostics_period_s: 1\nqueue_depth: 0\n", "c.yaml");
  ASSERT_TRUE(doc.ok());
  auto r = cn::parse_config(doc.value());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("c.yaml:topics: unknown key"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("c.yaml:queue_depth"), std::string::npos);
  EXPECT_NE(r.error().message.find("c.yaml:chain: missing required key"), std::string::npos);
}

TEST(CloudConditioner, PrefaultHeapIsOptionalAndBounded) {
  EXPECT_EQ(shipped().prefault_heap_mib, 256u);
  // Absent: 0 (off); beyond the allocator's 1 GiB trim threshold: an error naming the key.
  const std::string file = std::string(PITSENSE_SOURCE_DIR) + "/deploy/config/conditioner.yaml";
  std::string text;
  {
    std::ifstream in(file);
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("prefault_heap_mib:", 0) != 0) text += line + "\n";
    }
  }
  auto without = cn::parse_config(pitsense::config::load_string(text, "c.yaml").value());
  ASSERT_TRUE(without.ok()) << without.error().message;
  EXPECT_EQ(without->prefault_heap_mib, 0u);
  auto big = cn::parse_config(
      pitsense::config::load_string(text + "prefault_heap_mib: 2048\n", "c.yaml").value());
  ASSERT_FALSE(big.ok());
  EXPECT_NE(big.error().message.find("c.yaml:prefault_heap_mib"), std::string::npos)
      << big.error().message;
}

TEST(CloudConditioner, ConditionsACloudKeepingHeaderAndFields) {
  pc::testing::SweepParams sp;
  sp.target_points = 20000;
  sp.outlier_fraction = 0.01;
  const pitsense::msg::Header h{pitsense::UtcTime{123456789}, "site"};
  const auto in = pc::to_pointcloud2(pc::testing::sweep(sp), h);
  cn::Conditioner core(shipped().chain);
  auto out = core.process(in);
  ASSERT_TRUE(out.ok()) << out.error().to_string();
  EXPECT_EQ(out->header, h);
  EXPECT_EQ(out->fields, in.fields);
  EXPECT_LT(out->width, in.width);
  const auto d = core.diagnostics(pitsense::UtcTime{1});
  EXPECT_EQ(value(d, "clouds_conditioned"), "1");
  EXPECT_EQ(value(d, "stage.grid_outliers.points_in"), std::to_string(in.width));
  EXPECT_EQ(value(d, "stage.voxel.points_out"), std::to_string(out->width));
  EXPECT_NE(value(d, "stage.bilateral.ms"), "<absent>");
  EXPECT_EQ(d.status[0].level, pitsense::msg::DiagnosticStatus::kOk);
}

TEST(CloudConditioner, MalformedCloudIsRejectedCountedAndReported) {
  cn::Conditioner core(shipped().chain);
  pc::Cloud c;
  c.push_back({1, 2, 3}, 0, 0, 0, 0, 0, 0);
  auto bad = pc::to_pointcloud2(c, {});
  bad.data.resize(5);
  auto r = core.process(bad);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, "data_size_mismatch");
  const auto d = core.diagnostics(pitsense::UtcTime{1});
  EXPECT_EQ(value(d, "clouds_rejected"), "1");
  EXPECT_NE(value(d, "last_error").find("data_size_mismatch"), std::string::npos);
  EXPECT_EQ(d.status[0].level, pitsense::msg::DiagnosticStatus::kWarn);
  // and the next good cloud still goes through
  auto good = core.process(pc::to_pointcloud2(c, {}));
  EXPECT_TRUE(good.ok());
}

TEST(CloudConditioner, CoverageGapsMakeTheDiagnosticsWarnAndNameTheHole) {
  cn::Conditioner core(shipped().chain);
  EXPECT_EQ(value(core.diagnostics(pitsense::UtcTime{1}), "coverage_gaps"), "0");
  pc::CoverageMonitor m(pitsense::Duration::from_seconds(0.5));
  const pitsense::UtcTime t0{1'800'000'000'000'000'000};
  m.observe({t0, t0 + pitsense::Duration::from_seconds(5)});
  m.observe({t0 + pitsense::Duration::from_seconds(8), t0 + pitsense::Duration::from_seconds(9)});
  core.set_coverage(m.counters());
  const auto d = core.diagnostics(pitsense::UtcTime{1});
  EXPECT_EQ(d.status[0].level, pitsense::msg::DiagnosticStatus::kWarn);
  EXPECT_NE(d.status[0].message.find("1 coverage gap(s), sweeps lost upstream: last 3.0"),
            std::string::npos)
      << d.status[0].message;
  EXPECT_EQ(value(d, "coverage_gaps"), "1");
  EXPECT_EQ(value(d, "coverage_sweeps"), "2");
  EXPECT_EQ(value(d, "coverage_last_gap_s").substr(0, 3), "3.0");
}

// The live cloud's core (LiveStage): the shipped config turns it on (topics: the bus table); per-frame
// PointCloud2 in, the window out; malformed and mixed frames refused and counted.
TEST(CloudConditioner, LiveStageConditionsFramesIntoAWindow) {
  const auto c = shipped();
  EXPECT_TRUE(c.live_enabled);
  EXPECT_DOUBLE_EQ(c.live.window.seconds(), 2.0);
  EXPECT_DOUBLE_EQ(c.live_rate_hz, 10.0);
  auto live = pc::LiveConditioner::create(c.chain, c.live);
  ASSERT_TRUE(live.ok());
  cn::LiveStage stage(std::move(live).value(), "");
  pc::testing::SweepParams p;
  p.target_points = 12000;
  p.frame_step_deg = 0.4;
  p.lidars = 1;
  const pc::Cloud sweep = pc::testing::sweep(p);
  uint32_t frames = 0;
  for (uint32_t f : sweep.frame) frames = std::max(frames, f + 1);
  for (uint32_t f = 0; f < frames; ++f) {
    std::vector<bool> keep(sweep.size());
    for (size_t i = 0; i < sweep.size(); ++i) keep[i] = sweep.frame[i] == f;
    pc::Cloud one = sweep;
    one.filter(keep);
    pitsense::msg::Header h;
    h.stamp = pitsense::UtcTime::from_seconds(1.8e9 + 0.04 * f);
    h.frame_id = "site";
    stage.add(pc::to_pointcloud2(one, h));
  }
  pitsense::msg::PointCloud2 out;
  ASSERT_TRUE(stage.tick(&out));
  EXPECT_FALSE(stage.tick(&out));  // nothing new: nothing to publish
  EXPECT_EQ(out.header.frame_id, "site");
  auto w = pc::from_pointcloud2(out);
  ASSERT_TRUE(w.ok());
  EXPECT_TRUE(w->organized);
  EXPECT_GT(w->size(), sweep.size() / 2);
  EXPECT_LE(w->size(), sweep.size());
  EXPECT_EQ(stage.counters().frames_accepted, frames);
  // A cloud mixing two frame numbers, and one without frame/beam: refused, counted, WARN.
  pc::Cloud mixed = sweep;
  pitsense::msg::Header h;
  stage.add(pc::to_pointcloud2(mixed, h));
  mixed.organized = false;
  stage.add(pc::to_pointcloud2(mixed, h));
  EXPECT_EQ(stage.malformed(), 2u);
  const auto d = stage.diagnostics(false, 1);
  EXPECT_EQ(d.level, pitsense::msg::DiagnosticStatus::kWarn);
  const auto frozen = stage.diagnostics(true, 1);
  EXPECT_NE(frozen.message.find("frozen"), std::string::npos);
}
