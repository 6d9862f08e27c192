// The conditioner node's middleware-free core: config validation, stage statistics in
// diagnostics, malformed clouds rejected and counted.
#include <gtest/gtest.h>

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
