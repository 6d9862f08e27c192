#include "pitsense/cloud/coverage.hpp"

#include <algorithm>

namespace pitsense::cloud {

namespace {
constexpr size_t kRecentStarts = 16;
}

std::optional<CoverageGap> CoverageMonitor::observe(const SweepSpan& span) {
  const UtcTime end = std::max(span.start, span.end);
  if (std::find(recent_starts_.begin(), recent_starts_.end(), span.start) != recent_starts_.end()) {
    ++n_.repeated;
    return std::nullopt;
  }
  recent_starts_.push_back(span.start);
  if (recent_starts_.size() > kRecentStarts) recent_starts_.pop_front();
  ++n_.sweeps;
  if (!started_) {
    started_ = true;
    covered_end_ = end;
    return std::nullopt;
  }
  if (span.start < covered_end_) {
    ++n_.out_of_order;
    covered_end_ = std::max(covered_end_, end);
    return std::nullopt;
  }
  const CoverageGap gap{covered_end_, span.start};
  covered_end_ = end;
  if (gap.length() <= max_gap_) return std::nullopt;
  ++n_.gaps;
  n_.uncovered = n_.uncovered + gap.length();
  n_.last_gap = gap;
  return gap;
}

}  // namespace pitsense::cloud
