// Synchronizer -> timesync UDP frames (DESIGN §5), little-endian:
//   magic "PSYN" | u8 version=1 | u8 lidar index | u16 flags | u32 sequence |
//   i64 UTC ns at frame arrival | u32 payload length | payload | u32 CRC-32 (IEEE) of all before.
// One frame per datagram; a frame larger than one UDP datagram (65507 B) is rejected.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "pitsense/core/result.hpp"

namespace pitsense::codec::sync {

inline constexpr std::array<uint8_t, 4> kMagic{'P', 'S', 'Y', 'N'};
inline constexpr uint8_t kVersion = 1;
inline constexpr std::size_t kHeaderBytes = 24;   ///< magic..payload length
inline constexpr std::size_t kTrailerBytes = 4;   ///< CRC-32
inline constexpr std::size_t kMaxDatagramBytes = 65507;
inline constexpr std::size_t kMaxPayloadBytes = kMaxDatagramBytes - kHeaderBytes - kTrailerBytes;

/// Flag bits (u16). Unknown bits are carried through unchanged.
namespace flags {
inline constexpr uint16_t kTimeValid = 1u << 0;     ///< utc_ns is from a locked GPS time source
inline constexpr uint16_t kColaB = 1u << 1;         ///< payload is CoLa-B (else CoLa-A)
inline constexpr uint16_t kPpsHoldover = 1u << 2;   ///< time source is in holdover (no PPS)
}  // namespace flags

struct Frame {
  uint8_t version = kVersion;
  uint8_t lidar_index = 0;
  uint16_t flags = 0;
  uint32_t sequence = 0;
  int64_t utc_ns = 0;             ///< UTC at frame arrival [ns since 1970-01-01]
  std::vector<uint8_t> payload;   ///< one raw CoLa telegram, framing included
  bool operator==(const Frame&) const = default;
};

/// Serialises a frame. Errors: oversize (payload > kMaxPayloadBytes), bad_version (version != 1).
[[nodiscard]] Result<std::vector<uint8_t>> encode(const Frame& frame);

/// Parses exactly one datagram. Errors, checked in this order: oversize (> kMaxDatagramBytes),
/// truncated (< header+trailer), bad_magic, bad_version, bad_length (payload length field
/// disagrees with the datagram size), bad_crc.
[[nodiscard]] Result<Frame> decode(std::span<const uint8_t> datagram);

}  // namespace pitsense::codec::sync
