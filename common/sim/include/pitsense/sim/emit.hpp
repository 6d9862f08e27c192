// The one place where the simulator's physical values become wire structures (pitsense::codec):
// LidarFrame -> CoLa LMDscandata, GnssSample -> NMEA sentences, frame -> sync frame.
// Pure (no I/O). Target pitsense::sim_emit.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "pitsense/codec/cola.hpp"
#include "pitsense/codec/nmea.hpp"
#include "pitsense/codec/sync.hpp"
#include "pitsense/sim/gnss.hpp"
#include "pitsense/sim/lidar.hpp"

namespace pitsense::sim::emit {

/// LMDscandata content of a frame: DIST1..n 16-bit channels [mm] (scale 1, offset 0; ranges
/// >= 65.535 m become 0 = no echo), RSSI1..n 8-bit channels, device counters and ticks.
/// No time block (the device clock is not set, as on the real devices in fixtures/sick).
codec::cola::ScanData to_scandata(const LidarFrame& frame);

/// The sync frame the synchronizer sends for a frame (CoLa-B payload, time valid).
codec::sync::Frame to_sync_frame(const LidarFrame& frame, std::vector<uint8_t> telegram, uint32_t sequence);

/// Sentence structures for one GNSS epoch. ZDA only on whole seconds; GPFPD when enabled.
struct EpochSentences {
  codec::nmea::Gga gga;
  codec::nmea::Rmc rmc;
  codec::nmea::Gst gst;
  codec::nmea::Hdt hdt;
  codec::nmea::PashrAttitude pashr;
  std::optional<codec::nmea::Zda> zda;
  std::optional<codec::nmea::Gpfpd> gpfpd;
};
EpochSentences to_sentences(const GnssSample& g, int leap_seconds, bool gpfpd);
/// The encoded lines of one epoch in emission order (GGA RMC GST HDT PASHR [ZDA] [GPFPD]).
std::vector<std::string> encode_epoch(const GnssSample& g, int leap_seconds, bool gpfpd);

}  // namespace pitsense::sim::emit
