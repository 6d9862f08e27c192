// The chain.voxel key table (pitsense/cloud/voxel.hpp) is the one statement of its keys: the
// conditioner README's table is rendered from it and the shipped file, and parse_chain_config
// takes its ranges (no second default in code).
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "pitsense/cloud/chain.hpp"
#include "pitsense/cloud/voxel.hpp"

namespace pitsense::cloud {
namespace {

const std::string kSrc = PITSENSE_SOURCE_DIR;
const std::string kConfig = kSrc + "/deploy/config/conditioner.yaml";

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

TEST(VoxelKeys, ReadmeTableIsTheKeyTableWithTheShippedDefaults) {
  auto doc = config::load_file(kConfig);
  ASSERT_TRUE(doc.ok()) << doc.error().message;
  const std::string want = config::key_table_markdown("chain.voxel", kVoxelKeys, doc->root["chain"]["voxel"]);
  EXPECT_EQ(readme_block(kSrc + "/services/conditioner/README.md", "chain.voxel"), want)
      << "paste this into services/conditioner/README.md:\n" << want;
  EXPECT_NE(want.find("| `chain.voxel.leaf_m` | m | 0.05 | 0.001..1000 |"), std::string::npos) << want;
  EXPECT_NE(want.find("| `chain.voxel.min_leaf_m` | m | 0.0125 | 0.001..1000 |"), std::string::npos) << want;
}

TEST(VoxelKeys, ReaderTakesTheShippedValuesAndTheTablesRanges) {
  auto doc = config::load_file(kConfig);
  ASSERT_TRUE(doc.ok());
  {
    config::Reader r(doc.value());
    const ChainConfig c = parse_chain_config(r.root().child("chain"));
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(c.voxel.leaf_m, 0.05);
    EXPECT_EQ(c.voxel.min_leaf_m, 0.0125);  // the file's value; there is no other default
    EXPECT_EQ(c.voxel.max_points, 8u);
  }
  doc->root["chain"]["voxel"]["min_leaf_m"] = 2000;
  doc->root["chain"]["voxel"]["mode"] = "octree";
  config::Reader r(doc.value());
  (void)parse_chain_config(r.root().child("chain"));
  ASSERT_FALSE(r.ok());
  const std::string m = r.as_error().message;
  EXPECT_NE(m.find(kConfig + ":chain.voxel.min_leaf_m: value 2000 out of range [0.001, 1000]"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find(kConfig + ":chain.voxel.mode"), std::string::npos) << m;
}

}  // namespace
}  // namespace pitsense::cloud
