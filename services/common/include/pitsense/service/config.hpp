// Config helpers shared by the services' config loaders.
#pragma once

#include <string>

#include "pitsense/config/config.hpp"
#include "pitsense/io/socket.hpp"

namespace pitsense::service {

/// Reads a required "HOST:PORT" key; a malformed value is recorded as an error at the key.
inline io::Endpoint get_endpoint(config::Node& n, const std::string& key) {
  const std::string text = n.get<std::string>(key);
  auto ep = io::parse_endpoint(text);
  if (!ep.ok()) {
    if (!text.empty()) n.error(key, ep.error().message);
    return {};
  }
  return ep.value();
}

}  // namespace pitsense::service
