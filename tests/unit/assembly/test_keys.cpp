// The interpolation key table (pitsense/assembly/pose.hpp) is the one statement of its keys:
// the README table is rendered from it and the shipped file, the assembler's reader takes its
// ranges, the core checks lagrange_n / fit_degree with its numbers, and the core's field errors
// reach the file at their key.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "assembler_node.hpp"
#include "pitsense/assembly/pose.hpp"
#include "pitsense/assembly/sweep_assembler.hpp"

namespace pitsense::assembler {
namespace {

const std::string kSrc = PITSENSE_SOURCE_DIR;
const std::string kConfig = kSrc + "/deploy/config/assembler.yaml";

std::string readme_block(const std::string& path, const std::string& section) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  const std::string open = "<!-- keys: " + section + " -->\n";
  const auto a = text.find(open);
  const auto b = text.find("<!-- /keys -->", a);
  if (a == std::string::npos || b == std::string::npos) return "(no block '" + section + "')";
  return text.substr(a + open.size(), b - a - open.size());
}

TEST(InterpolationKeys, ReadmeTableIsTheKeyTableWithTheShippedDefaults) {
  auto doc = config::load_file(kConfig);
  ASSERT_TRUE(doc.ok()) << doc.error().message;
  const std::string want =
      config::key_table_markdown("interpolation", assembly::kInterpolationKeys, doc->root["interpolation"]);
  EXPECT_EQ(readme_block(kSrc + "/common/assembly/README.md", "interpolation"), want)
      << "paste this into common/assembly/README.md:\n" << want;
  // Known rows: the range comes from the evaluator's limits.
  EXPECT_NE(want.find("| `interpolation.lagrange_n` | samples | 3 | 1..8 |"), std::string::npos) << want;
  EXPECT_NE(want.find("| `interpolation.fit_degree` | — | 2 | 1..3 |"), std::string::npos) << want;
}

TEST(InterpolationKeys, ReaderAndCoreUseTheTablesRange) {
  EXPECT_EQ(key_spec(assembly::kInterpolationKeys, "lagrange_n").max, assembly::kMaxWindow);
  auto doc = config::load_file(kConfig);
  ASSERT_TRUE(doc.ok());
  doc->root["interpolation"]["lagrange_n"] = 9;
  auto c = parse_config(doc.value());
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().message.find(kConfig + ":interpolation.lagrange_n: value 9 out of range [1, 8]"),
            std::string::npos)
      << c.error().message;
  assembly::InterpolationConfig ic{.method = assembly::InterpolationMethod::kLocalFit,
                                   .lagrange_n = 9,
                                   .fit_window = Duration::from_seconds(0.2),
                                   .fit_degree = 0};
  const auto e = assembly::check(ic);
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[0].key, "interpolation.lagrange_n");
  EXPECT_EQ(e[0].reason, "must be in 1..8");
  EXPECT_EQ(e[1].key, "interpolation.fit_degree");
  EXPECT_EQ(e[1].reason, "must be in 1..3");
}

TEST(InterpolationKeys, CoreFieldErrorsReachTheFileAtTheirKey) {
  auto doc = config::load_file(kConfig);
  ASSERT_TRUE(doc.ok());
  doc->root["lidars"][1]["id"] = doc->root["lidars"][0]["id"].as<std::string>();
  doc->root["queues"]["max_pose_wait_s"] = 0.1;  // not longer than fit_window_s (0.2)
  auto c = parse_config(doc.value());
  ASSERT_FALSE(c.ok());
  const std::string& m = c.error().message;
  EXPECT_NE(m.find(kConfig + ":lidars[1].id: duplicate id 'left'\n"), std::string::npos) << m;
  EXPECT_NE(m.find(kConfig + ":queues.max_pose_wait_s: must exceed interpolation.fit_window_s"),
            std::string::npos)
      << m;
}

}  // namespace
}  // namespace pitsense::assembler
