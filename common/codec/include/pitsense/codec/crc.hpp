// Checksums used by the wire formats (all pure functions, table-driven).
#pragma once

#include <cstdint>
#include <span>
#include <string_view>

namespace pitsense::codec {

/// CRC-32/IEEE 802.3 (zlib, PNG): reflected polynomial 0xEDB88320, init 0xFFFFFFFF, final XOR
/// 0xFFFFFFFF. crc32_ieee("123456789") == 0xCBF43926. Used by sync frames.
[[nodiscard]] uint32_t crc32_ieee(std::span<const uint8_t> data) noexcept;

/// NovAtel ASCII/binary CRC-32: same reflected polynomial, init 0, no final XOR.
/// Computed over the bytes between '#' and '*'.
[[nodiscard]] uint32_t crc32_novatel(std::span<const uint8_t> data) noexcept;
[[nodiscard]] uint32_t crc32_novatel(std::string_view data) noexcept;

/// XOR of all bytes (CoLa-B checksum over the payload; NMEA checksum between '$' and '*').
[[nodiscard]] uint8_t xor8(std::span<const uint8_t> data) noexcept;
[[nodiscard]] uint8_t xor8(std::string_view data) noexcept;

}  // namespace pitsense::codec
