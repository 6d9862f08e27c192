// OVERVIEW
// CoverageMonitor: which stretches of time the sweep clouds received downstream did not cover.
// A sweep lost upstream (an assembler killed mid-sweep, a partition, a dropped sample) shows up
// as a hole between the end of one sweep and the start of the next; consecutive sweeps of a
// healthy pipeline abut within a frame period.
//
//   CoverageMonitor m(Duration::from_seconds(0.5));
//   if (auto gap = m.observe(span)) log("no sweep covers", gap->from, gap->to);
//
// Rules, per observed span [start, end]:
//   - the first span sets the baseline (nothing before it is known);
//   - the same start as an earlier one is a repeat (a transient-local replay after a restart),
//     counted and ignored;
//   - a start before the covered end is out of order (or overlapping): counted, no gap;
//   - otherwise a hole of start - covered_end longer than max_gap is a gap: counted, summed,
//     returned, and kept as the last gap.
// Pure: no clock, no I/O; the caller serialises calls.
#pragma once

#include <cstdint>
#include <deque>
#include <optional>

#include "pitsense/core/time.hpp"

namespace pitsense::cloud {

struct SweepSpan {
  UtcTime start;  // header.stamp of the sweep cloud
  UtcTime end;    // its last point's time
};

struct CoverageGap {
  UtcTime from, to;  // end of the last covered sweep, start of the next one
  [[nodiscard]] Duration length() const { return to - from; }
};

struct CoverageCounters {
  uint64_t sweeps = 0, gaps = 0, repeated = 0, out_of_order = 0;
  Duration uncovered{};  // total length of all gaps
  std::optional<CoverageGap> last_gap;
};

class CoverageMonitor {
 public:
  explicit CoverageMonitor(Duration max_gap) : max_gap_(max_gap) {}
  std::optional<CoverageGap> observe(const SweepSpan& span);
  [[nodiscard]] const CoverageCounters& counters() const { return n_; }
  [[nodiscard]] Duration max_gap() const { return max_gap_; }

 private:
  Duration max_gap_;
  CoverageCounters n_;
  bool started_ = false;
  UtcTime covered_end_;
  std::deque<UtcTime> recent_starts_;  // bounded: repeats of the last few sweeps
};

}  // namespace pitsense::cloud
