// UTC assembly across NMEA sentences (see nmea.hpp: TimeAssembler).
#include "pitsense/codec/nmea.hpp"

#include <cmath>

namespace pitsense::codec::nmea {
namespace {

constexpr int64_t kDayNs = 86'400'000'000'000;
constexpr int64_t kHalfDayNs = kDayNs / 2;
/// 1980-01-06, the GPS epoch, in days since 1970-01-01.
constexpr int64_t kGpsEpochDays = days_from_civil(1980, 1, 6);

// Years outside the GPS era are refused: before 1980 no GNSS time exists, and int64
// nanoseconds since 1970 end in 2262, so 2200 keeps every later day arithmetic in range.
constexpr int kMinYear = 1980;
constexpr int kMaxYear = 2200;

bool valid_date(int y, unsigned m, unsigned d) {
  if (y < kMinYear || y > kMaxYear) return false;
  if (m < 1 || m > 12 || d < 1) return false;
  static constexpr unsigned kDays[] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  const bool leap = (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
  return d <= kDays[m - 1] + (m == 2 && leap ? 1u : 0u);
}

}  // namespace

UtcTime gps_to_utc(int week, double seconds_of_week, int leap_seconds) {
  const int64_t whole = (kGpsEpochDays * 86400 + int64_t{week} * 604800 - leap_seconds) * 1'000'000'000;
  return UtcTime{whole + std::llround(seconds_of_week * 1e9)};
}

int resolve_two_digit_year(int yy, int reference_year) noexcept {
  const int base = reference_year - 50;
  const int r = ((yy - base) % 100 + 100) % 100;
  return base + r;
}

TimeAssembler::TimeAssembler(int reference_year, int leap_seconds)
    : reference_year_(reference_year), leap_seconds_(leap_seconds) {}

std::optional<UtcTime> TimeAssembler::utc_of(const TimeOfDay& t) const {
  if (!date_days_) return std::nullopt;
  const int64_t tod = t.ns_since_midnight();
  int64_t days = *date_days_;
  if (tod < date_tod_ns_ - kHalfDayNs) days += 1;        // crossed midnight since the date
  else if (tod > date_tod_ns_ + kHalfDayNs) days -= 1;   // a late sentence from before midnight
  return UtcTime{days * kDayNs + tod};
}

std::optional<UtcTime> TimeAssembler::update(const Sentence& s) {
  auto set_date = [&](int year, unsigned month, unsigned day, const TimeOfDay& t) {
    if (!valid_date(year, month, day)) return false;
    date_days_ = days_from_civil(year, month, day);
    date_tod_ns_ = t.ns_since_midnight();
    return true;
  };
  auto with_time = [&](const std::optional<TimeOfDay>& t) -> std::optional<UtcTime> {
    if (!t) return std::nullopt;
    auto u = utc_of(*t);
    if (u) {
      // Advance the stored date across midnight so later roll-overs are relative to it.
      const int64_t days = u->ns >= 0 ? u->ns / kDayNs : (u->ns - kDayNs + 1) / kDayNs;
      if (days > *date_days_) {
        date_days_ = days;
        date_tod_ns_ = t->ns_since_midnight();
      }
      last_ = u;
    }
    return u;
  };
  auto gps = [&](const std::optional<int>& week, const std::optional<double>& sec) -> std::optional<UtcTime> {
    if (!week || !sec || *sec < 0 || *sec >= 604800.0) return std::nullopt;
    const UtcTime u = gps_to_utc(*week, *sec, leap_seconds_);
    const int64_t days = u.ns >= 0 ? u.ns / kDayNs : (u.ns - kDayNs + 1) / kDayNs;
    date_days_ = days;
    date_tod_ns_ = u.ns - days * kDayNs;
    last_ = u;
    return u;
  };
  return std::visit(
      [&](const auto& x) -> std::optional<UtcTime> {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, Zda>) {
          if (x.date && x.time && set_date(x.date->year, x.date->month, x.date->day, *x.time)) {
            century_from_zda_ = x.date->year;
          }
          return with_time(x.time);
        } else if constexpr (std::is_same_v<T, Rmc>) {
          if (x.date && x.time) {
            const int ref = century_from_zda_ ? *century_from_zda_ : reference_year_;
            const int year = x.date->two_digit_year ? resolve_two_digit_year(x.date->year, ref) : x.date->year;
            set_date(year, x.date->month, x.date->day, *x.time);
          }
          return with_time(x.time);
        } else if constexpr (std::is_same_v<T, Gga> || std::is_same_v<T, Gns> ||
                             std::is_same_v<T, Gst> || std::is_same_v<T, PashrAttitude>) {
          return with_time(x.time);
        } else if constexpr (std::is_same_v<T, Gpfpd> || std::is_same_v<T, Gpchc>) {
          return gps(x.gps_week, x.gps_seconds);
        } else if constexpr (std::is_same_v<T, Inspva>) {
          return gps(x.week, x.seconds);
        } else {
          return std::nullopt;
        }
      },
      s);
}

}  // namespace pitsense::codec::nmea
