// OVERVIEW
// The raw-capture format (docs/capture.md): every byte a device-facing service read from a
// sensor or wrote to it, with its arrival times, one file per stream. Pure encode/decode over
// byte buffers; the files are written by pitsense::io::CaptureFile and read by
// `pitsense replay-raw`.
//
// File (little-endian):
//   header  "PSRAWCAP" | u16 version (1) | u8 kind | u8 0 | u16 n | name[n] | u16 m |
//           endpoint[m] | u32 crc32_ieee(version .. endpoint)
//   record  "PSRC" | i64 utc_ns | i64 mono_ns | u8 direction | u32 length | bytes[length] |
//           u32 crc32_ieee(utc_ns .. bytes)
// utc_ns: the host's UTC clock at arrival (or before the write); mono_ns: its monotonic clock,
// which orders and paces a replay. `endpoint` is what the service was configured with: the
// UDP address it bound, the TCP address it connected to, or the serial device path.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "pitsense/core/result.hpp"

namespace pitsense::codec::capture {

inline constexpr uint16_t kVersion = 1;
inline constexpr uint32_t kMaxRecordBytes = 1u << 20;  // larger: "oversize"
inline constexpr size_t kMaxTextBytes = 1024;           // name, endpoint

enum class Kind : uint8_t {
  cola_tcp = 1,     // LMS5xx CoLa-A/B over TCP (both directions)
  sync_udp = 2,     // synchronizer frames over UDP
  nmea_udp = 3,     // NMEA 0183 / INS over UDP
  nmea_tcp = 4,     // NMEA over a TCP client connection (both directions: set-up lines)
  nmea_serial = 5,  // NMEA over a serial line (both directions)
};
enum class Direction : uint8_t { from_device = 0, to_device = 1 };

[[nodiscard]] std::string_view to_string(Kind k) noexcept;
[[nodiscard]] std::optional<Kind> kind_from_string(std::string_view s) noexcept;

struct StreamHeader {
  Kind kind = Kind::sync_udp;
  std::string name;      // e.g. "lidar-left-cola", "sync", "gnss"
  std::string endpoint;  // e.g. "127.0.0.1:2111", "/dev/ttyUSB0"
};

struct Record {
  int64_t utc_ns = 0;
  int64_t mono_ns = 0;
  Direction direction = Direction::from_device;
  std::vector<uint8_t> bytes;
};

/// Errors: "oversize" (name or endpoint over kMaxTextBytes).
[[nodiscard]] Result<std::vector<uint8_t>> encode_header(const StreamHeader& h);
/// Appends one record to `out`. Errors: "oversize" (more than kMaxRecordBytes bytes).
[[nodiscard]] Status append_record(std::vector<uint8_t>& out, int64_t utc_ns, int64_t mono_ns,
                                   Direction d, std::span<const uint8_t> bytes);

struct Capture {
  StreamHeader header;
  std::vector<Record> records;
  /// A file cut short inside its last record (the writer was killed): the records before it
  /// are complete and checked; this says where the cut begins. Corruption is an error instead.
  std::optional<size_t> truncated_at;
};

/// A whole capture file. Errors (codec Errc codes, `where` = "byte N"): bad_magic, bad_version,
/// bad_field (unknown kind or direction), bad_crc, oversize, truncated (inside the header).
[[nodiscard]] Result<Capture> decode(std::span<const uint8_t> file);
/// The same checks without copying a record out: `records` stays empty (header and
/// truncated_at are set). For a file that may be large (a capture continued after a restart).
[[nodiscard]] Result<Capture> check(std::span<const uint8_t> file);

}  // namespace pitsense::codec::capture
