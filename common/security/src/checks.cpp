#include "pitsense/security/checks.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>

namespace pitsense::security {

namespace {
constexpr int64_t kNsPerS = 1'000'000'000;

// Howard Hinnant's days_from_civil (proleptic Gregorian).
int64_t days_from_civil(int64_t y, unsigned m, unsigned d) {
  y -= m <= 2;
  const int64_t era = (y >= 0 ? y : y - 399) / 400;
  const unsigned yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<int64_t>(doe) - 719468;
}

bool leap(int64_t y) { return (y % 4 == 0 && y % 100 != 0) || y % 400 == 0; }

std::string days_text(Duration d) {
  const int64_t tenths = d.ns / (8640LL * kNsPerS);  // 0.1 day
  return std::to_string(tenths / 10) + "." + std::to_string(tenths % 10);
}

std::string trim(std::string_view s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return std::string(s.substr(b, e - b));
}

/// Text between <tag> and </tag> starting at pos; npos if absent.
bool element(std::string_view xml, std::string_view tag, size_t from, size_t to, std::string& out,
             size_t* end = nullptr) {
  const std::string open = "<" + std::string(tag) + ">", close = "</" + std::string(tag) + ">";
  const size_t b = xml.find(open, from);
  if (b == std::string_view::npos || b >= to) return false;
  const size_t e = xml.find(close, b + open.size());
  if (e == std::string_view::npos || e > to) return false;
  out = std::string(xml.substr(b + open.size(), e - b - open.size()));
  if (end) *end = e + close.size();
  return true;
}

/// Strips XML comments so a commented-out grant is not read.
std::string without_comments(std::string_view xml) {
  std::string out;
  size_t i = 0;
  while (i < xml.size()) {
    const size_t b = xml.find("<!--", i);
    if (b == std::string_view::npos) {
      out.append(xml.substr(i));
      break;
    }
    out.append(xml.substr(i, b - i));
    const size_t e = xml.find("-->", b + 4);
    if (e == std::string_view::npos) break;
    i = e + 3;
  }
  return out;
}
}  // namespace

std::string to_string(Level l) {
  switch (l) {
    case Level::kOk: return "ok";
    case Level::kWarn: return "warn";
    case Level::kError: return "error";
  }
  return "error";
}

Finding check_validity(const std::string& what, UtcTime not_before, UtcTime not_after, UtcTime now,
                       Duration warn_ahead) {
  if (now < not_before) {
    return {Level::kError, "not_yet_valid",
            what + " is not valid before " + not_before.iso8601() + " (now " + now.iso8601() +
                "): check this host's clock or issue a new one"};
  }
  if (now > not_after) {
    return {Level::kError, "expired",
            what + " expired at " + not_after.iso8601() + " (now " + now.iso8601() +
                "): rotate it (docs/deployment.md, DDS Security)"};
  }
  const Duration left = not_after - now;
  if (left < warn_ahead) {
    return {Level::kWarn, "expires_soon",
            what + " expires at " + not_after.iso8601() + ", in " + days_text(left) +
                " days: rotate it (docs/deployment.md, DDS Security)"};
  }
  return {Level::kOk, "ok", what + " valid until " + not_after.iso8601()};
}

Finding check_key_mode(const std::string& path, uint32_t mode) {
  std::string oct(4, '0');
  for (int i = 0; i < 4; ++i) oct[3 - i] = static_cast<char>('0' + ((mode >> (3 * i)) & 7u));
  if ((mode & 077u) != 0) {
    return {Level::kError, "key_exposed",
            "private key " + path + " has mode " + oct +
                ": readable or writable by group or others; allowed: owner only (chmod 600 " + path +
                ")"};
  }
  if ((mode & 0400u) == 0) {
    return {Level::kError, "key_unreadable",
            "private key " + path + " has mode " + oct + ": its owner cannot read it (chmod 600 " +
                path + ")"};
  }
  return {Level::kOk, "ok", "private key " + path + " mode " + oct + " (owner only)"};
}

Result<UtcTime> parse_xsd_datetime(std::string_view t) {
  auto bad = [&](const std::string& why) -> Error {
    return make_error("bad_datetime",
                      "'" + std::string(t) + "' is not an xs:dateTime YYYY-MM-DDThh:mm:ss[.f][Z|+hh:mm]: " + why);
  };
  auto num = [&](size_t pos, size_t len, int64_t& v) {
    if (pos + len > t.size()) return false;
    for (size_t i = pos; i < pos + len; ++i)
      if (!std::isdigit(static_cast<unsigned char>(t[i]))) return false;
    std::from_chars(t.data() + pos, t.data() + pos + len, v);
    return true;
  };
  int64_t y, mo, d, h, mi, s;
  if (!num(0, 4, y) || t.size() < 19 || t[4] != '-' || !num(5, 2, mo) || t[7] != '-' ||
      !num(8, 2, d) || t[10] != 'T' || !num(11, 2, h) || t[13] != ':' || !num(14, 2, mi) ||
      t[16] != ':' || !num(17, 2, s)) {
    return bad("layout");
  }
  static constexpr int kDays[] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  if (mo < 1 || mo > 12) return bad("month " + std::to_string(mo));
  const int64_t dim = kDays[mo - 1] + (mo == 2 && leap(y) ? 1 : 0);
  if (d < 1 || d > dim) return bad("day " + std::to_string(d) + " of month " + std::to_string(mo));
  if (h > 23 || mi > 59 || s > 59) return bad("time of day");
  size_t i = 19;
  int64_t frac_ns = 0;
  if (i < t.size() && t[i] == '.') {
    size_t j = i + 1;
    int64_t scale = 100'000'000;
    while (j < t.size() && std::isdigit(static_cast<unsigned char>(t[j]))) {
      frac_ns += (t[j] - '0') * scale;
      scale /= 10;
      ++j;
    }
    if (j == i + 1) return bad("empty fraction");
    i = j;
  }
  int64_t offset_s = 0;
  if (i < t.size()) {
    if (t[i] == 'Z' && i + 1 == t.size()) {
      ++i;
    } else if ((t[i] == '+' || t[i] == '-') && i + 6 == t.size() && t[i + 3] == ':') {
      int64_t oh, om;
      if (!num(i + 1, 2, oh) || !num(i + 4, 2, om) || oh > 14 || om > 59) return bad("offset");
      offset_s = (oh * 3600 + om * 60) * (t[i] == '+' ? 1 : -1);
      i += 6;
    } else {
      return bad("trailing text");
    }
  }
  const int64_t secs = days_from_civil(y, static_cast<unsigned>(mo), static_cast<unsigned>(d)) * 86400 +
                       h * 3600 + mi * 60 + s - offset_s;
  return UtcTime{secs * kNsPerS + frac_ns};
}

Result<std::vector<GrantValidity>> permissions_grants(std::string_view raw) {
  const std::string xml = without_comments(raw);
  std::vector<GrantValidity> out;
  size_t pos = 0;
  for (;;) {
    const size_t g = xml.find("<grant", pos);
    if (g == std::string::npos) break;
    const size_t ge = xml.find("</grant>", g);
    if (ge == std::string::npos) return make_error("bad_permissions", "a <grant> is not closed");
    GrantValidity v;
    std::string nb, na, validity;
    if (!element(xml, "subject_name", g, ge, v.subject)) {
      return make_error("bad_permissions", "a <grant> has no <subject_name>");
    }
    v.subject = trim(v.subject);
    if (!element(xml, "validity", g, ge, validity) || !element(validity, "not_before", 0, validity.size(), nb) ||
        !element(validity, "not_after", 0, validity.size(), na)) {
      return make_error("bad_permissions", "grant for '" + v.subject + "' has no <validity> with <not_before> and <not_after>");
    }
    auto b = parse_xsd_datetime(trim(nb));
    if (!b.ok()) return make_error("bad_permissions", "grant for '" + v.subject + "': not_before " + b.error().message);
    auto a = parse_xsd_datetime(trim(na));
    if (!a.ok()) return make_error("bad_permissions", "grant for '" + v.subject + "': not_after " + a.error().message);
    v.not_before = b.value();
    v.not_after = a.value();
    out.push_back(std::move(v));
    pos = ge + 8;
  }
  if (out.empty()) return make_error("bad_permissions", "no <grant> in the permissions document");
  return out;
}

bool same_subject(std::string_view a, std::string_view b) {
  auto rdns = [](std::string_view s) {
    std::vector<std::string> v;
    size_t i = 0;
    while (i <= s.size()) {
      size_t c = s.find(',', i);
      if (c == std::string_view::npos) c = s.size();
      std::string part = trim(s.substr(i, c - i));
      const size_t eq = part.find('=');
      if (eq != std::string::npos) part = trim(part.substr(0, eq)) + "=" + trim(part.substr(eq + 1));
      if (!part.empty()) v.push_back(part);
      i = c + 1;
    }
    std::sort(v.begin(), v.end());
    return v;
  };
  const auto ra = rdns(a), rb = rdns(b);
  return !ra.empty() && ra == rb;
}

std::string default_identity(const std::string& name) {
  const std::string prefix = "pitsense-";
  return name.rfind(prefix, 0) == 0 ? name.substr(prefix.size()) : name;
}

bool valid_identity_name(const std::string& n) {
  if (n.empty() || n == "." || n == "..") return false;
  return std::all_of(n.begin(), n.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-';
  });
}

}  // namespace pitsense::security
