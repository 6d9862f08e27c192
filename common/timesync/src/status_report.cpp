// Status aggregation (status_report.hpp).
#include "pitsense/timesync/status_report.hpp"

#include <sstream>

namespace pitsense::timesync {

StatusReport build_status_report(const GlobalStatusInput& g,
                                 const std::vector<LidarStatusInput>& lidars) {
  StatusReport r;
  const GateState& gs = g.gate;
  const UtcTime stamp = g.stamp;
  msg::TimeSyncStatus& global = r.global;
  global.header.stamp = stamp;
  global.locked = gs.open;
  global.source = g.time_from_nmea ? msg::TimeSyncStatus::kSourceNmea
                                   : msg::TimeSyncStatus::kSourceHardwareSync;
  global.reason = gs.reason;
  msg::DiagnosticArray& diag = r.diagnostics;
  diag.header.stamp = stamp;
  msg::DiagnosticStatus gd;
  gd.name = "pitsense-timesync: gnss time";
  gd.level = gs.open ? msg::DiagnosticStatus::kOk : msg::DiagnosticStatus::kError;
  gd.message = gs.reason;
  gd.values = {{"mode", g.direct ? "direct" : "hardware_sync"},
               {"time_messages", std::to_string(g.time_messages)},
               {"time_invalid", std::to_string(g.time_invalid)},
               {"sync_crc_errors", std::to_string(g.sync_crc_errors)},
               {"sync_decode_errors", std::to_string(g.sync_decode_errors)},
               {"unknown_lidar", std::to_string(g.unknown_lidar)},
               {"nmea_messages", std::to_string(g.nmea_messages)},
               {"nmea_errors", std::to_string(g.nmea_errors)}};
  if (g.capturing) {
    gd.values.push_back({"capture_records", std::to_string(g.capture_records)});
    gd.values.push_back({"capture_errors", std::to_string(g.capture_errors)});
    if (g.capture_errors > 0 && gd.level == msg::DiagnosticStatus::kOk) {
      gd.level = msg::DiagnosticStatus::kWarn;
      gd.message += "; raw capture failed to write " + std::to_string(g.capture_errors) + " record(s)";
    }
  }
  diag.status.push_back(gd);
  for (const LidarStatusInput& l : lidars) {
    const FrameCounters& c = l.sequence;
    const TickToUtcStats& es = l.estimator;
    msg::TimeSyncStatus s = global;
    s.lidar_id = l.id;
    const bool est_ok = !g.direct || l.estimator_locked;
    const LmsSessionStatus* cs = l.cola;
    const bool link_ok = !cs || cs->state == LmsState::kStreaming;
    s.locked = gs.open && est_ok && link_ok;
    if (!link_ok) {
      s.reason = "CoLa link " + std::string(to_string(cs->state)) +
                 (cs->last_error.empty() ? std::string() : ": " + cs->last_error);
    } else if (!gs.open) {
      s.reason = gs.reason;
    } else if (!est_ok) {
      std::ostringstream r;
      r << "tick->UTC estimator not locked (" << es.samples << " samples, residual "
        << es.residual_rms_us << " us)";
      s.reason = r.str();
    } else {
      s.reason = "ok";
    }
    s.offset_s = es.offset_s;
    s.drift_ppm = es.drift_ppm;
    s.residual_rms_us = es.residual_rms_us;
    s.frames_ok = l.published;
    s.frames_lost = c.lost;
    s.frames_duplicate = c.duplicates;
    s.frames_out_of_order = c.out_of_order;
    s.time_jumps = c.time_jumps;
    s.crc_errors = l.crc_errors;
    s.decode_errors = l.decode_errors;
    global.frames_ok += s.frames_ok;
    global.frames_lost += s.frames_lost;
    global.frames_duplicate += s.frames_duplicate;
    global.frames_out_of_order += s.frames_out_of_order;
    global.time_jumps += s.time_jumps;
    global.crc_errors += s.crc_errors;
    global.decode_errors += s.decode_errors;

    msg::DiagnosticStatus d;
    d.name = "pitsense-timesync: lidar " + l.id;
    d.hardware_id = "lidar_" + l.id;
    const bool cola_trouble =
        cs &&
        (cs->startup_failures || cs->watchdog_timeouts || cs->sfa_errors || cs->wrong_dialect ||
         cs->framing_errors || cs->checksum_errors || cs->decode_errors || cs->device_reboots);
    const bool trouble =
        c.lost || c.time_jumps || l.crc_errors || l.decode_errors || c.out_of_order || cola_trouble;
    d.level = !s.locked ? msg::DiagnosticStatus::kError
              : trouble ? msg::DiagnosticStatus::kWarn
                        : msg::DiagnosticStatus::kOk;
    d.message = s.reason;
    auto kv = [&](const std::string& k, auto v) {
      std::ostringstream o;
      o << v;
      d.values.push_back({k, o.str()});
    };
    kv("connection", l.connection);
    kv("received", l.received);
    kv("published", l.published);
    kv("gated_before_time_valid", l.gated);
    kv("not_locked", l.not_locked);
    kv("lost", c.lost);
    kv("gaps", c.gaps);
    kv("duplicates", c.duplicates);
    kv("retransmissions", c.retransmissions);
    kv("out_of_order", c.out_of_order);
    kv("resyncs", c.resyncs);
    kv("time_jumps", c.time_jumps);
    kv("crc_errors", l.crc_errors);
    kv("decode_errors", l.decode_errors);
    kv("drift_ppm", es.drift_ppm);
    kv("residual_rms_us", es.residual_rms_us);
    kv("prediction_sigma_us", es.prediction_sigma_us);
    if (!l.last_error.empty()) kv("last_error", l.last_error);
    if (cs) {
      kv("cola_state", to_string(cs->state));
      if (!cs->step.empty()) kv("cola_step", cs->step);
      kv("device", cs->device_ident);
      kv("firmware", cs->firmware);
      kv("cola_last_error", cs->last_error);
      if (cs->last_sfa_code) kv("last_sfa_code", *cs->last_sfa_code);
      kv("connects", cs->connects);
      kv("startups_ok", cs->startups_ok);
      kv("startup_failures", cs->startup_failures);
      kv("watchdog_timeouts", cs->watchdog_timeouts);
      kv("sfa_errors", cs->sfa_errors);
      kv("wrong_dialect", cs->wrong_dialect);
      kv("cola_framing_errors", cs->framing_errors);
      kv("cola_checksum_errors", cs->checksum_errors);
      kv("cola_decode_errors", cs->decode_errors);
      kv("unexpected_answers", cs->unexpected_answers);
      kv("ignored_during_startup", cs->ignored_during_startup);
      kv("events_while_streaming", cs->events_while_streaming);
      kv("device_reboots", cs->device_reboots);
      kv("link_losses", cs->link_losses);
      kv("busy_polls", cs->busy_polls);
      kv("discontinuities", cs->discontinuities);
      kv("tick_clock_resets", l.tick_clock_resets);
      kv("reconnect_backoff_s", l.backoff_s);
    }
    diag.status.push_back(d);
    r.lidars.push_back(s);
  }
  return r;
}

}  // namespace pitsense::timesync
