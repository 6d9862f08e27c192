// Error kinds shared by every decoder in pitsense::codec.
// Every failure is a pitsense::Error whose `code` is one of the stable snake_case names below
// and whose `where` is the byte offset ("byte N") inside the decoded input.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include "pitsense/core/result.hpp"

namespace pitsense::codec {

/// The closed set of codec error kinds. The string form (to_code) is the contract.
enum class Errc {
  truncated,          ///< input ends before the structure does
  oversize,           ///< a length/count exceeds a configured or protocol bound
  bad_magic,          ///< wrong start bytes (sync "PSYN", CoLa STX / 02020202, NMEA '$'/'#')
  bad_version,        ///< sync frame version != 1
  bad_length,         ///< a length field disagrees with the bytes present
  bad_crc,            ///< CRC-32 mismatch (sync frames, NovAtel ASCII)
  bad_checksum,       ///< XOR checksum mismatch (CoLa-B, NMEA) or missing NMEA checksum
  bad_count,          ///< a field count or element count is wrong for the sentence/telegram
  bad_number,         ///< a field that must be numeric is not (or is out of range)
  bad_field,          ///< a non-numeric field has an invalid value (e.g. hemisphere 'X')
  trailing_bytes,     ///< bytes left over after a complete structure
  unknown_command,    ///< CoLa command type/name not handled by the decoder asked
  unknown_sentence,   ///< NMEA/NovAtel sentence type not supported (count and skip it)
  garbage,            ///< Framer/LineSplitter: bytes between telegrams that were skipped
};

/// Stable code string, e.g. "bad_checksum".
[[nodiscard]] std::string_view to_code(Errc e) noexcept;

/// Builds a pitsense::Error with code to_code(e), `where` = "byte <offset>".
[[nodiscard]] Error make_error(Errc e, std::string message, std::size_t offset);

/// True when `err.code == to_code(e)`.
[[nodiscard]] bool is(const Error& err, Errc e) noexcept;

}  // namespace pitsense::codec
