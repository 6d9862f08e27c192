// Private: field parsing/formatting helpers shared by the NMEA decoder and encoder.
#pragma once

#include <charconv>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "pitsense/codec/errors.hpp"
#include "pitsense/codec/nmea.hpp"

namespace pitsense::codec::nmea::detail {

/// Strict decimal: optional sign, digits, at most one '.', at least one digit. No exponent,
/// no "nan"/"inf", no spaces.
inline bool parse_double(std::string_view f, double& v) {
  if (f.empty()) return false;
  std::size_t i = 0;
  bool neg = false;
  if (f[0] == '+' || f[0] == '-') { neg = f[0] == '-'; i = 1; }
  bool digit = false, dot = false;
  for (std::size_t k = i; k < f.size(); ++k) {
    if (f[k] >= '0' && f[k] <= '9') digit = true;
    else if (f[k] == '.' && !dot) dot = true;
    else return false;
  }
  if (!digit) return false;
  std::string_view body = f.substr(i);
  // from_chars rejects a leading '.', so handle ".5" by hand.
  std::string tmp;
  if (body[0] == '.') { tmp = "0"; tmp += body; body = tmp; }
  double x = 0;
  auto [p, ec] = std::from_chars(body.data(), body.data() + body.size(), x);
  if (ec != std::errc() || p != body.data() + body.size()) return false;
  v = neg ? -x : x;
  return true;
}

inline bool parse_int(std::string_view f, int64_t& v) {
  if (f.empty()) return false;
  std::size_t i = (f[0] == '+') ? 1 : 0;
  if (i == f.size()) return false;
  auto [p, ec] = std::from_chars(f.data() + i, f.data() + f.size(), v);
  return ec == std::errc() && p == f.data() + f.size();
}

/// Splits on ',' (no allocation for the fields themselves).
inline std::vector<std::string_view> split(std::string_view s, char sep = ',') {
  std::vector<std::string_view> out;
  std::size_t b = 0;
  for (;;) {
    const std::size_t e = s.find(sep, b);
    if (e == std::string_view::npos) { out.push_back(s.substr(b)); break; }
    out.push_back(s.substr(b, e - b));
    b = e + 1;
  }
  return out;
}

/// Field cursor with typed getters; the first failure is kept with its byte offset.
class Fields {
 public:
  Fields(std::vector<std::string_view> f, std::string_view line) : f_(std::move(f)), line_(line) {}
  [[nodiscard]] std::size_t size() const { return f_.size(); }
  [[nodiscard]] std::string_view raw(std::size_t i) const { return i < f_.size() ? f_[i] : std::string_view{}; }
  [[nodiscard]] std::size_t offset(std::size_t i) const {
    return i < f_.size() ? static_cast<std::size_t>(f_[i].data() - line_.data()) : line_.size();
  }
  bool fail(Errc e, std::size_t i, std::string msg) {
    if (!err_) err_ = make_error(e, std::move(msg), offset(i));
    return false;
  }
  [[nodiscard]] const std::optional<Error>& error() const { return err_; }

  std::optional<double> dbl(std::size_t i) {
    const auto f = raw(i);
    if (f.empty()) return std::nullopt;
    double v;
    if (!parse_double(f, v)) { fail(Errc::bad_number, i, "field " + std::to_string(i) + " is not a number"); return std::nullopt; }
    return v;
  }
  std::optional<int> integer(std::size_t i, int64_t lo = INT32_MIN, int64_t hi = INT32_MAX) {
    const auto f = raw(i);
    if (f.empty()) return std::nullopt;
    int64_t v;
    if (!parse_int(f, v) || v < lo || v > hi) {
      fail(Errc::bad_number, i, "field " + std::to_string(i) + " is not an integer in range");
      return std::nullopt;
    }
    return static_cast<int>(v);
  }
  std::optional<uint32_t> hex32(std::size_t i) {
    const auto f = raw(i);
    if (f.empty()) return std::nullopt;
    uint32_t v = 0;
    auto [p, ec] = std::from_chars(f.data(), f.data() + f.size(), v, 16);
    if (ec != std::errc() || p != f.data() + f.size()) {
      fail(Errc::bad_number, i, "field " + std::to_string(i) + " is not hex");
      return std::nullopt;
    }
    return v;
  }
  std::optional<uint32_t> u32(std::size_t i) {
    const auto f = raw(i);
    if (f.empty()) return std::nullopt;
    uint32_t v = 0;
    auto [p, ec] = std::from_chars(f.data(), f.data() + f.size(), v, 10);
    if (ec != std::errc() || p != f.data() + f.size()) {
      fail(Errc::bad_number, i, "field " + std::to_string(i) + " is not an unsigned integer");
      return std::nullopt;
    }
    return v;
  }
  std::optional<char> chr(std::size_t i) {
    const auto f = raw(i);
    if (f.empty()) return std::nullopt;
    if (f.size() != 1) { fail(Errc::bad_field, i, "field " + std::to_string(i) + " must be one character"); return std::nullopt; }
    return f[0];
  }
  /// hhmmss[.sss]
  std::optional<TimeOfDay> time(std::size_t i) {
    const auto f = raw(i);
    if (f.empty()) return std::nullopt;
    auto bad = [&] { fail(Errc::bad_number, i, "field " + std::to_string(i) + " is not hhmmss.ss"); return std::nullopt; };
    if (f.size() < 6) return bad();
    for (int k = 0; k < 6; ++k) if (f[k] < '0' || f[k] > '9') return bad();
    const int hh = (f[0] - '0') * 10 + (f[1] - '0'), mm = (f[2] - '0') * 10 + (f[3] - '0');
    double ss;
    if (!parse_double(f.substr(4), ss) || f[4] == '-' || f[4] == '+') return bad();
    if (hh > 23 || mm > 59 || ss >= 61.0) return bad();
    return TimeOfDay{static_cast<uint8_t>(hh), static_cast<uint8_t>(mm), ss};
  }
  /// ddmmyy (two-digit year)
  std::optional<Date> date6(std::size_t i) {
    const auto f = raw(i);
    if (f.empty()) return std::nullopt;
    if (f.size() != 6) { fail(Errc::bad_number, i, "date is not ddmmyy"); return std::nullopt; }
    for (char c : f) if (c < '0' || c > '9') { fail(Errc::bad_number, i, "date is not ddmmyy"); return std::nullopt; }
    const int d = (f[0] - '0') * 10 + (f[1] - '0'), m = (f[2] - '0') * 10 + (f[3] - '0'),
              y = (f[4] - '0') * 10 + (f[5] - '0');
    if (d < 1 || d > 31 || m < 1 || m > 12) { fail(Errc::bad_number, i, "date out of range"); return std::nullopt; }
    return Date{y, static_cast<uint8_t>(m), static_cast<uint8_t>(d), true};
  }
  /// (d)ddmm.mmmm + hemisphere field; signed degrees.
  std::optional<double> latlon(std::size_t i, bool is_lat) {
    const auto f = raw(i);
    const auto h = raw(i + 1);
    if (f.empty() && h.empty()) return std::nullopt;
    if (f.empty() || h.size() != 1) { fail(Errc::bad_field, i, "coordinate without hemisphere"); return std::nullopt; }
    const char pos = is_lat ? 'N' : 'E', neg = is_lat ? 'S' : 'W';
    if (h[0] != pos && h[0] != neg) { fail(Errc::bad_field, i + 1, "bad hemisphere"); return std::nullopt; }
    double v;
    if (!parse_double(f, v) || v < 0) { fail(Errc::bad_number, i, "coordinate is not ddmm.mmmm"); return std::nullopt; }
    const double deg = std::floor(v / 100.0);
    const double min = v - deg * 100.0;
    if (min >= 60.0 || deg > (is_lat ? 90 : 180)) { fail(Errc::bad_number, i, "coordinate out of range"); return std::nullopt; }
    const double r = deg + min / 60.0;
    return h[0] == neg ? -r : r;
  }

 private:
  std::vector<std::string_view> f_;
  std::string_view line_;
  std::optional<Error> err_;
};

// ----------------------------------------------------------------------------------------- out

inline void put_fixed(std::string& o, double v, int decimals) {
  char buf[64];
  auto [p, ec] = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, decimals);
  if (ec == std::errc()) o.append(buf, p);
}
inline void put_int(std::string& o, int64_t v, int width = 0) {
  char buf[32];
  auto [p, ec] = std::to_chars(buf, buf + sizeof buf, v < 0 ? -v : v);
  if (v < 0) o.push_back('-');
  for (int n = static_cast<int>(p - buf); n < width; ++n) o.push_back('0');
  o.append(buf, p);
}

class Out {
 public:
  explicit Out(std::string_view address) : s_(address) {}
  Out& f(const std::optional<double>& v, int decimals) { s_ += ','; if (v) put_fixed(s_, *v, decimals); return *this; }
  /// Signed with explicit '+' (PASHR style).
  Out& fs(const std::optional<double>& v, int decimals) {
    s_ += ',';
    if (v) {
      const double x = *v == 0.0 ? 0.0 : *v;  // -0.0 prints as "+0.00", never "+-0.00"
      if (x >= 0) s_ += '+';
      put_fixed(s_, x, decimals);
    }
    return *this;
  }
  Out& i(const std::optional<int>& v, int width = 0) { s_ += ','; if (v) put_int(s_, *v, width); return *this; }
  Out& c(const std::optional<char>& v) { s_ += ','; if (v) s_ += *v; return *this; }
  Out& s(std::string_view v) { s_ += ','; s_ += v; return *this; }
  Out& time(const std::optional<TimeOfDay>& t, int decimals = 2) {
    s_ += ',';
    if (!t) return *this;
    // Round in integer units so 59.999 never prints as 60.00.
    int64_t scale = 1;
    for (int k = 0; k < decimals; ++k) scale *= 10;
    int64_t u = std::llround((t->hour * 3600.0 + t->minute * 60.0 + t->second) * static_cast<double>(scale));
    const int64_t day = 86400 * scale;
    u %= day;
    const int64_t frac = u % scale;
    int64_t secs = u / scale;
    put_int(s_, secs / 3600, 2);
    put_int(s_, (secs / 60) % 60, 2);
    put_int(s_, secs % 60, 2);
    if (decimals > 0) { s_ += '.'; put_int(s_, frac, decimals); }
    return *this;
  }
  Out& latlon(const std::optional<double>& v, bool is_lat, int decimals = 7) {
    if (!v) { s_ += ",,"; return *this; }
    int64_t scale = 1;
    for (int k = 0; k < decimals; ++k) scale *= 10;
    const int64_t total = std::llround(std::fabs(*v) * 60.0 * static_cast<double>(scale));
    const int64_t deg = total / (60 * scale), rem = total % (60 * scale);
    s_ += ',';
    put_int(s_, deg, is_lat ? 2 : 3);
    put_int(s_, rem / scale, 2);
    s_ += '.';
    put_int(s_, rem % scale, decimals);
    s_ += ',';
    s_ += is_lat ? (*v < 0 ? 'S' : 'N') : (*v < 0 ? 'W' : 'E');
    return *this;
  }
  Out& date6(const std::optional<Date>& d) {
    s_ += ',';
    if (!d) return *this;
    put_int(s_, d->day, 2);
    put_int(s_, d->month, 2);
    put_int(s_, ((d->year % 100) + 100) % 100, 2);
    return *this;
  }
  [[nodiscard]] const std::string& body() const { return s_; }

 private:
  std::string s_;
};

}  // namespace pitsense::codec::nmea::detail
