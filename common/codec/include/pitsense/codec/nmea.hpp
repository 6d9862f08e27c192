// NMEA 0183 sentences and the common INS sentences (GPFPD, GPCHC, NovAtel #INSPVAA).
//
// OVERVIEW
//  - decode(line): one sentence, with or without CR/LF; checksum required and verified
//    ("*hh" XOR for '$' sentences, "*hhhhhhhh" CRC-32 for NovAtel '#' logs).
//  - Empty fields are std::nullopt, never zero. Latitude/longitude are signed degrees
//    (S and W negative). Talker ids GP GN GL GA GB BD HE ... are kept as given.
//  - encode(x): "$...*hh\r\n" with the checksum; fields that are nullopt are left empty.
//  - LineSplitter turns a byte stream into lines (CRLF or LF), bounded.
//  - TimeAssembler builds UTC from time-of-day and dates spread over sentences.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "pitsense/core/result.hpp"
#include "pitsense/core/time.hpp"

namespace pitsense::codec::nmea {

inline constexpr std::size_t kMaxLineBytes = 1024;   ///< longer lines are oversize

/// UTC time of day. second carries the fraction as sent (e.g. 13.25).
struct TimeOfDay {
  uint8_t hour = 0, minute = 0;
  double second = 0;
  [[nodiscard]] int64_t ns_since_midnight() const;
  bool operator==(const TimeOfDay&) const = default;
};

/// A calendar date. `year` is the full year when known (ZDA), else the 2-digit value 0..99 with
/// two_digit_year = true (RMC); TimeAssembler resolves the century.
struct Date {
  int year = 0;
  uint8_t month = 0, day = 0;
  bool two_digit_year = false;
  bool operator==(const Date&) const = default;
};

/// GGA fix quality, field 6.
enum class FixQuality : uint8_t {
  invalid = 0, gps = 1, dgps = 2, pps = 3, rtk_fixed = 4, rtk_float = 5, dead_reckoning = 6,
  manual = 7, simulation = 8,
};

/// FAA mode indicator (RMC/VTG/GNS/GLL field, NMEA 2.3+), and THS mode.
enum class FaaMode : char {
  autonomous = 'A', differential = 'D', estimated = 'E', rtk_float = 'F', manual = 'M',
  not_valid = 'N', precise = 'P', rtk_fixed = 'R', simulator = 'S', invalid_v = 'V',
};
/// Maps FAA mode to the equivalent GGA quality (F->rtk_float, R->rtk_fixed, D->dgps, ...).
[[nodiscard]] FixQuality to_fix_quality(FaaMode mode) noexcept;
/// Parses a single mode character (nullopt for anything unknown).
[[nodiscard]] std::optional<FaaMode> faa_mode_from_char(char c) noexcept;

struct Gga {
  std::string talker = "GP";
  std::optional<TimeOfDay> time;
  std::optional<double> lat_deg, lon_deg;
  std::optional<FixQuality> quality;
  std::optional<int> satellites;
  std::optional<double> hdop;
  std::optional<double> altitude_msl_m;
  std::optional<double> geoid_separation_m;   ///< geoid above ellipsoid; HAE = MSL + this
  std::optional<double> dgps_age_s;
  std::optional<int> dgps_station;
  bool operator==(const Gga&) const = default;
};

struct Rmc {
  std::string talker = "GP";
  std::optional<TimeOfDay> time;
  std::optional<bool> valid;                 ///< 'A' true, 'V' false
  std::optional<double> lat_deg, lon_deg;
  std::optional<double> speed_knots;
  std::optional<double> course_deg;          ///< true course over ground
  std::optional<Date> date;                  ///< two_digit_year = true
  std::optional<double> magnetic_variation_deg;  ///< east positive
  std::optional<FaaMode> mode;
  std::optional<char> nav_status;            ///< NMEA 4.1 field 13
  bool operator==(const Rmc&) const = default;
};

struct Zda {
  std::string talker = "GP";
  std::optional<TimeOfDay> time;
  std::optional<Date> date;                  ///< 4-digit year
  std::optional<int> zone_hours, zone_minutes;
  bool operator==(const Zda&) const = default;
};

struct Gst {
  std::string talker = "GP";
  std::optional<TimeOfDay> time;
  std::optional<double> rms;
  std::optional<double> semi_major_sigma_m, semi_minor_sigma_m, orientation_deg;
  std::optional<double> lat_sigma_m, lon_sigma_m, alt_sigma_m;
  bool operator==(const Gst&) const = default;
};

struct Hdt {
  std::string talker = "GP";
  std::optional<double> heading_deg;         ///< true heading
  bool operator==(const Hdt&) const = default;
};

struct Ths {
  std::string talker = "GP";
  std::optional<double> heading_deg;
  std::optional<FaaMode> mode;               ///< A autonomous, E estimated, M manual, S sim, V invalid
  bool operator==(const Ths&) const = default;
};

/// $PASHR attitude form (OxTS, Applanix, Hemisphere...):
/// $PASHR,hhmmss.sss,heading,T,roll,pitch,heave,roll_sigma,pitch_sigma,heading_sigma,gnss_quality,ins_status
/// Told apart from the Ashtech form by field 1 being a time (digits), not letters.
struct PashrAttitude {
  std::optional<TimeOfDay> time;
  std::optional<double> heading_deg;         ///< true heading
  std::optional<double> roll_deg, pitch_deg, heave_m;
  std::optional<double> roll_sigma_deg, pitch_sigma_deg, heading_sigma_deg;
  std::optional<int> gnss_quality;           ///< 0 none, 1 GPS, 2 RTK/DGPS (vendor-specific)
  std::optional<int> ins_status;             ///< 0 aligned ... (vendor-specific)
  bool operator==(const PashrAttitude&) const = default;
};

/// $PASHR,<ID>,... Ashtech lettered form (POS, ATT, SAT, RID, ...). For ATT the attitude fields
/// are filled: $PASHR,ATT,<seconds of week>,heading,pitch,roll,mrms,brms,reset_flag.
struct PashrAshtech {
  std::string message_id;                    ///< e.g. "ATT", "POS"
  std::vector<std::string> fields;           ///< fields after the id, raw
  std::optional<double> week_seconds;        ///< ATT only
  std::optional<double> heading_deg, pitch_deg, roll_deg;   ///< ATT only
  bool operator==(const PashrAshtech&) const = default;
};

struct Gns {
  std::string talker = "GN";
  std::optional<TimeOfDay> time;
  std::optional<double> lat_deg, lon_deg;
  std::string modes;                         ///< one char per constellation (e.g. "RR"), "" if empty
  std::optional<int> satellites;
  std::optional<double> hdop, altitude_msl_m, geoid_separation_m, dgps_age_s;
  std::optional<int> dgps_station;
  std::optional<char> nav_status;
  bool operator==(const Gns&) const = default;
};

struct Vtg {
  std::string talker = "GP";
  std::optional<double> course_true_deg, course_magnetic_deg, speed_knots, speed_kmh;
  std::optional<FaaMode> mode;
  bool operator==(const Vtg&) const = default;
};

/// $GPFPD (Asensing / BDStar INS): GPSWeek,GPSTime,Heading,Pitch,Roll,Lat,Lon,Alt,Ve,Vn,Vu,
/// Baseline,NSV1,NSV2,Status.
struct Gpfpd {
  std::optional<int> gps_week;
  std::optional<double> gps_seconds;         ///< seconds of week
  std::optional<double> heading_deg, pitch_deg, roll_deg;
  std::optional<double> lat_deg, lon_deg, altitude_m;
  std::optional<double> vel_east_mps, vel_north_mps, vel_up_mps;
  std::optional<double> baseline_m;
  std::optional<int> satellites_antenna1, satellites_antenna2;
  std::string status;                        ///< two hex digits, e.g. "0B"
  bool operator==(const Gpfpd&) const = default;
};

/// $GPCHC (CHC / Huace INS): GPSWeek,GPSTime,Heading,Pitch,Roll,GyroX,GyroY,GyroZ,AccX,AccY,AccZ,
/// Lat,Lon,Alt,Ve,Vn,Vu,V,NSV1,NSV2,Status,Age,Warning.
struct Gpchc {
  std::optional<int> gps_week;
  std::optional<double> gps_seconds;
  std::optional<double> heading_deg, pitch_deg, roll_deg;
  std::optional<double> gyro_x_dps, gyro_y_dps, gyro_z_dps;
  std::optional<double> acc_x_g, acc_y_g, acc_z_g;
  std::optional<double> lat_deg, lon_deg, altitude_m;
  std::optional<double> vel_east_mps, vel_north_mps, vel_up_mps, speed_mps;
  std::optional<int> satellites_antenna1, satellites_antenna2;
  std::optional<int> status;
  std::optional<double> age_s;
  std::string warning;
  bool operator==(const Gpchc&) const = default;
};

/// NovAtel #INSPVAA (ASCII, CRC-32). Header fields then
/// week;seconds,lat,lon,height,north_vel,east_vel,up_vel,roll,pitch,azimuth,status.
struct Inspva {
  std::string port;                          ///< header: e.g. "COM1"
  std::optional<uint32_t> sequence;
  std::optional<double> idle_time_pct;
  std::string time_status;                   ///< e.g. "FINESTEERING"
  std::optional<int> header_week;
  std::optional<double> header_seconds;
  std::optional<uint32_t> receiver_status;   ///< hex in the header
  std::optional<uint32_t> reserved;
  std::optional<uint32_t> receiver_sw_version;
  std::optional<int> week;
  std::optional<double> seconds;             ///< GPS seconds of week
  std::optional<double> lat_deg, lon_deg, height_m;  ///< height above ellipsoid
  std::optional<double> north_vel_mps, east_vel_mps, up_vel_mps;
  std::optional<double> roll_deg, pitch_deg, azimuth_deg;
  std::string ins_status;                    ///< e.g. "INS_ALIGNMENT_COMPLETE"
  bool operator==(const Inspva&) const = default;
};

using Sentence = std::variant<Gga, Rmc, Zda, Gst, Hdt, Ths, PashrAttitude, PashrAshtech, Gns,
                              Vtg, Gpfpd, Gpchc, Inspva>;

/// Sentence type without talker, e.g. "GGA", "PASHR", "GPFPD", "INSPVAA".
[[nodiscard]] std::string_view type_name(const Sentence& s) noexcept;

/// Decodes one line. Errors: truncated (no '*'), bad_magic (no '$'/'#'), bad_checksum,
/// bad_crc (NovAtel), bad_count, bad_number, bad_field, oversize (> kMaxLineBytes),
/// unknown_sentence (well-formed and checksummed, but a type we do not decode).
[[nodiscard]] Result<Sentence> decode(std::string_view line);

/// Encoders: a complete line with checksum and CRLF.
[[nodiscard]] std::string encode(const Gga& s);
[[nodiscard]] std::string encode(const Rmc& s);
[[nodiscard]] std::string encode(const Zda& s);
[[nodiscard]] std::string encode(const Gst& s);
[[nodiscard]] std::string encode(const Hdt& s);
[[nodiscard]] std::string encode(const Ths& s);
[[nodiscard]] std::string encode(const PashrAttitude& s);
[[nodiscard]] std::string encode(const PashrAshtech& s);
[[nodiscard]] std::string encode(const Gns& s);
[[nodiscard]] std::string encode(const Vtg& s);
[[nodiscard]] std::string encode(const Gpfpd& s);
[[nodiscard]] std::string encode(const Gpchc& s);
[[nodiscard]] std::string encode(const Inspva& s);
[[nodiscard]] std::string encode(const Sentence& s);

/// Wraps a body ("GPGGA,...") into "$<body>*hh\r\n".
[[nodiscard]] std::string frame_sentence(std::string_view body);

/// Byte stream -> lines. Accepts CRLF, LF or lone CR. A line longer than kMaxLineBytes is
/// reported once as Errc::oversize and skipped up to its end. Lines are returned without the
/// terminator; empty lines are skipped. Not thread-safe.
class LineSplitter {
 public:
  struct Line {
    std::string text;
    uint64_t stream_offset = 0;   ///< offset of the first byte of the line
  };
  void push(std::span<const uint8_t> bytes);
  void push(std::string_view bytes);
  [[nodiscard]] std::optional<Result<Line>> pop();
  /// Returns the unterminated tail as a line (end of file). nullopt when empty.
  [[nodiscard]] std::optional<Result<Line>> flush();

 private:
  std::string buf_;
  std::size_t head_ = 0;
  uint64_t base_offset_ = 0;
  bool discarding_ = false;   ///< inside an oversize line
};

/// GPS time (week, seconds of week) to UTC, given GPS-UTC leap seconds.
[[nodiscard]] UtcTime gps_to_utc(int week, double seconds_of_week, int leap_seconds = kDefaultLeapSeconds);

/// Resolves a 2-digit year with a sliding 100-year window centred on reference_year:
/// the result is the year ≡ yy (mod 100) in [reference_year - 50, reference_year + 49].
/// E.g. reference 2026: 14 -> 2014, 75 -> 2075, 77 -> 1977.
[[nodiscard]] int resolve_two_digit_year(int yy, int reference_year) noexcept;

/// Builds UTC across sentences. Feed every decoded sentence in stream order; update() returns
/// the UTC of the sentence when it carries a time of day and a date is known (or the sentence
/// carries GPS week/seconds). Date sources: ZDA (4-digit year, preferred: once seen, its century
/// is used for later RMC dates) and RMC (2-digit year, resolved with resolve_two_digit_year
/// around reference_year). A time of day that falls more than 12 h before the time at which the
/// date was learned is taken to be on the next day (midnight roll-over between date updates).
class TimeAssembler {
 public:
  /// reference_year: the caller's idea of "now" (e.g. from the host clock or config), injected.
  explicit TimeAssembler(int reference_year, int leap_seconds = kDefaultLeapSeconds);
  std::optional<UtcTime> update(const Sentence& s);
  /// UTC of a time of day on the current date, if a date is known.
  [[nodiscard]] std::optional<UtcTime> utc_of(const TimeOfDay& t) const;
  [[nodiscard]] bool has_date() const noexcept { return date_days_.has_value(); }
  [[nodiscard]] std::optional<UtcTime> last() const noexcept { return last_; }

 private:
  int reference_year_;
  int leap_seconds_;
  std::optional<int> century_from_zda_;
  std::optional<int64_t> date_days_;      ///< days since 1970 of the known date
  int64_t date_tod_ns_ = 0;               ///< time of day when the date was learned
  std::optional<UtcTime> last_;
};

}  // namespace pitsense::codec::nmea
