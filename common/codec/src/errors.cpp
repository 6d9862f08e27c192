#include "pitsense/codec/errors.hpp"

namespace pitsense::codec {

std::string_view to_code(Errc e) noexcept {
  switch (e) {
    case Errc::truncated: return "truncated";
    case Errc::oversize: return "oversize";
    case Errc::bad_magic: return "bad_magic";
    case Errc::bad_version: return "bad_version";
    case Errc::bad_length: return "bad_length";
    case Errc::bad_crc: return "bad_crc";
    case Errc::bad_checksum: return "bad_checksum";
    case Errc::bad_count: return "bad_count";
    case Errc::bad_number: return "bad_number";
    case Errc::bad_field: return "bad_field";
    case Errc::trailing_bytes: return "trailing_bytes";
    case Errc::unknown_command: return "unknown_command";
    case Errc::unknown_sentence: return "unknown_sentence";
    case Errc::garbage: return "garbage";
  }
  return "unknown";
}

Error make_error(Errc e, std::string message, std::size_t offset) {
  return Error{std::string(to_code(e)), std::move(message), "byte " + std::to_string(offset)};
}

bool is(const Error& err, Errc e) noexcept { return err.code == to_code(e); }

}  // namespace pitsense::codec
