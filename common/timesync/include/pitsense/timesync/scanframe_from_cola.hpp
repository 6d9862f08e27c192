// Adapter: decoded CoLa LMDscandata (pitsense::codec::cola::ScanData) -> msg::ScanFrame.
// The only file of pitsense::timesync that sees a codec type (library pitsense::timesync_cola).
//   echoes[k]  <- DIST<k+1> (ranges, metres, NaN for raw 0/1) and RSSI<k+1> (intensities)
//   start_angle_rad, angle_increment_rad <- DIST1 start angle / step (1/10000°), −90° offset
//   beam_dt_s = (1/f_scan)·(step/360°); scan_period_s = 1/f_scan
//   device_ticks_start_us / tx_us <- time since start-up / time of transmission
#pragma once

#include <string>

#include "pitsense/codec/cola.hpp"
#include "pitsense/core/result.hpp"
#include "pitsense/core/time.hpp"
#include "pitsense/msgs/msgs.hpp"

namespace pitsense::timesync {

struct ScanFrameContext {
  std::string lidar_id;      // frame_id becomes "lidar_<id>"
  UtcTime first_beam;        // header.stamp
  uint32_t flags = 0;        // msg::ScanFrame::kFlag*
  float range_min_m = 0.0f;
  float range_max_m = 80.0f;
};

/// Errors: no_range_channel (no DIST1), bad_scan_geometry (zero frequency/step),
/// channel_mismatch (an RSSI channel whose length differs from its DIST channel).
Result<msg::ScanFrame> scan_frame_from_cola(const codec::cola::ScanData& d,
                                            const ScanFrameContext& ctx);

/// Hardware-sync first-beam time: arrival − latency, minus the device's own
/// scan-to-transmission delay (time_of_transmission − time_since_startup) when
/// subtract_device_tx_delay is set (then `latency` is the wire part only).
UtcTime first_beam_from_arrival(UtcTime arrival, Duration latency, bool subtract_device_tx_delay,
                                const codec::cola::ScanData& d);

}  // namespace pitsense::timesync
