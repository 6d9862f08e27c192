// Base64 (RFC 4648 §4, standard alphabet, '=' padding): the encoding of the schema field of a
// foxglove.websocket.v1 advertise. Written here because Debian's Boost keeps its base64 in a
// detail namespace; it is 40 lines and checked against the RFC's test vectors.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "pitsense/core/result.hpp"

namespace pitsense::gateway {

[[nodiscard]] std::string base64_encode(std::span<const uint8_t> bytes);
[[nodiscard]] std::string base64_encode(std::string_view bytes);
/// Strict: length a multiple of 4, only alphabet characters, padding only at the end.
/// Error "bad_base64" with the offending offset in `where`.
[[nodiscard]] Result<std::vector<uint8_t>> base64_decode(std::string_view text);

}  // namespace pitsense::gateway
