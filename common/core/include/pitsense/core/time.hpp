// Time types that do not mix (STYLE §3): UTC wall time, the steady clock and a sensor's own
// microsecond tick counter are distinct types; converting between them is explicit.
#pragma once

#include <chrono>
#include <compare>
#include <cstdint>
#include <string>

namespace pitsense {

/// A signed duration in nanoseconds.
struct Duration {
  int64_t ns = 0;

  static constexpr Duration from_seconds(double s) { return Duration{static_cast<int64_t>(s * 1e9 + (s >= 0 ? 0.5 : -0.5))}; }
  static constexpr Duration from_ms(int64_t ms) { return Duration{ms * 1'000'000}; }
  static constexpr Duration from_us(int64_t us) { return Duration{us * 1'000}; }
  [[nodiscard]] constexpr double seconds() const { return static_cast<double>(ns) * 1e-9; }
  constexpr auto operator<=>(const Duration&) const = default;
  constexpr Duration operator+(Duration o) const { return {ns + o.ns}; }
  constexpr Duration operator-(Duration o) const { return {ns - o.ns}; }
  constexpr Duration operator-() const { return {-ns}; }
};

/// UTC time (GPS time minus leap seconds) as nanoseconds since the Unix epoch.
/// This is the time of every stamp on the bus (DESIGN §4).
struct UtcTime {
  int64_t ns = 0;

  static constexpr UtcTime from_seconds(double s) { return UtcTime{Duration::from_seconds(s).ns}; }
  [[nodiscard]] constexpr double seconds() const { return static_cast<double>(ns) * 1e-9; }
  constexpr auto operator<=>(const UtcTime&) const = default;
  constexpr UtcTime operator+(Duration d) const { return {ns + d.ns}; }
  constexpr UtcTime operator-(Duration d) const { return {ns - d.ns}; }
  constexpr Duration operator-(UtcTime o) const { return {ns - o.ns}; }
  /// ISO 8601 with nanoseconds, e.g. 2026-12-13T10:00:00.000000000Z.
  [[nodiscard]] std::string iso8601() const;
};

/// Monotonic host time (CLOCK_MONOTONIC) in nanoseconds; for timeouts and latencies only.
struct SteadyTime {
  int64_t ns = 0;

  static SteadyTime now() {
    return SteadyTime{std::chrono::duration_cast<std::chrono::nanoseconds>(
                          std::chrono::steady_clock::now().time_since_epoch())
                          .count()};
  }
  constexpr auto operator<=>(const SteadyTime&) const = default;
  constexpr SteadyTime operator+(Duration d) const { return {ns + d.ns}; }
  constexpr Duration operator-(SteadyTime o) const { return {ns - o.ns}; }
};

/// A sensor's free-running microsecond counter (SICK "time since start-up"), 32 bits, wraps.
struct SensorTicks {
  uint32_t us = 0;
  constexpr auto operator<=>(const SensorTicks&) const = default;
  /// Signed difference modulo 2^32 (correct across one wrap-around).
  [[nodiscard]] constexpr int64_t delta_us(SensorTicks earlier) const {
    return static_cast<int32_t>(us - earlier.us);
  }
};

/// GPS - UTC leap seconds in force since 2017-01-01 (configurable where used).
inline constexpr int kDefaultLeapSeconds = 18;

/// Days since 1970-01-01 for a proleptic Gregorian date (Howard Hinnant's algorithm).
constexpr int64_t days_from_civil(int64_t y, unsigned m, unsigned d) {
  y -= m <= 2;
  const int64_t era = (y >= 0 ? y : y - 399) / 400;
  const auto yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m > 2 ? m - 3 : m + 9) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<int64_t>(doe) - 719468;
}

/// UTC time from calendar fields; `second` may carry a fraction.
constexpr UtcTime utc_from_civil(int year, unsigned month, unsigned day, unsigned hour,
                                 unsigned minute, double second) {
  const int64_t days = days_from_civil(year, month, day);
  const int64_t whole = days * 86400 + hour * 3600 + minute * 60;
  return UtcTime{whole * 1'000'000'000 + Duration::from_seconds(second).ns};
}

}  // namespace pitsense
