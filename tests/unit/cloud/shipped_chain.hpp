// Test/bench helper: the chain configuration shipped in deploy/config/conditioner.yaml (the
// including target defines PITSENSE_SOURCE_DIR). Exits with the config errors if it does not
// parse: a tool measuring or fingerprinting the shipped chain has nothing to run without it.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <string>

#include "pitsense/cloud/chain.hpp"
#include "pitsense/config/config.hpp"

namespace pitsense::cloud::testing {

inline ChainConfig load_shipped_chain() {
  auto doc = config::load_file(std::string(PITSENSE_SOURCE_DIR) + "/deploy/config/conditioner.yaml");
  if (!doc) {
    std::fprintf(stderr, "%s\n", doc.error().to_string().c_str());
    std::exit(2);
  }
  config::Reader r(doc.value());
  auto root = r.root();
  ChainConfig cfg = parse_chain_config(root.child("chain"));
  if (!r.ok()) {
    for (const auto& e : r.errors()) std::fprintf(stderr, "%s\n", e.c_str());
    std::exit(2);
  }
  return cfg;
}

}  // namespace pitsense::cloud::testing
