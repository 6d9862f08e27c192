// OVERVIEW
// Pure start-up checks of a service's DDS Security identity (issue: secure mine network). The
// facts come from outside (certificate dates read with OpenSSL, a file's st_mode, the
// permissions XML text); these functions only decide: ok, warn (expires soon) or error.
//
//   auto f = security::check_validity("certificate cert.pem", nb, na, now, security::kWarnAhead);
//   if (f.level == security::Level::kError) refuse to start; if kWarn, diagnostics WARN.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "pitsense/core/result.hpp"
#include "pitsense/core/time.hpp"

namespace pitsense::security {

enum class Level { kOk, kWarn, kError };
std::string to_string(Level l);

struct Finding {
  Level level = Level::kOk;
  std::string code;     // stable: ok, expires_soon, expired, not_yet_valid, key_exposed, ...
  std::string message;  // names the file and what to do
};

/// Warn this long before a certificate or permissions grant expires.
inline constexpr Duration kWarnAhead{30LL * 86400 * 1'000'000'000};

/// `what` (e.g. "identity certificate /etc/.../cert.pem") valid from not_before to not_after:
/// error if now is outside [not_before, not_after], warn if not_after - now < warn_ahead.
Finding check_validity(const std::string& what, UtcTime not_before, UtcTime not_after, UtcTime now,
                       Duration warn_ahead = kWarnAhead);

/// A private key file's POSIX mode bits (st_mode & 07777): any group or other permission is an
/// error (key_exposed), so is a key its owner cannot read (key_unreadable).
Finding check_key_mode(const std::string& path, uint32_t mode);

/// "2026-12-22T08:00:00" (xs:dateTime as in the DDS Security permissions document; an optional
/// fraction and a 'Z' or +hh:mm / -hh:mm offset are accepted) -> UTC. Without an offset the
/// time is UTC. Days are checked against the month (leap years included).
Result<UtcTime> parse_xsd_datetime(std::string_view text);

struct GrantValidity {
  std::string subject;  // <subject_name>
  UtcTime not_before, not_after;
};
/// The <subject_name> and <validity> of every <grant> in a permissions document (plain text of
/// the XML; the signature is checked elsewhere). Error when there is no grant or a date is bad.
Result<std::vector<GrantValidity>> permissions_grants(std::string_view xml);

/// "CN=a, O=b" and "O=b,CN=a" name the same subject: RDNs compared as a set of key=value with
/// the whitespace around ',' and '=' ignored (as DDS Security's access control compares them).
bool same_subject(std::string_view a, std::string_view b);

/// The identity a participant uses by default: its name without the "pitsense-" prefix
/// ("pitsense-assembler" -> "assembler"). An identity is a folder name: [A-Za-z0-9_.-]+, not
/// "." or "..".
std::string default_identity(const std::string& participant_name);
bool valid_identity_name(const std::string& name);

}  // namespace pitsense::security
