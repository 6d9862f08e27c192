// pitsense.Status encoding: this translation unit must not see pitsense/core/result.hpp
// (include/pitsense/gateway/status.hpp says why).
#include "pitsense/gateway/status.hpp"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/descriptor.pb.h>
#include <google/protobuf/timestamp.pb.h>

#include <set>

#include "pitsense/Status.pb.h"
#include "proto_util.hpp"

namespace pitsense::gateway {

namespace gp = google::protobuf;

namespace {
using detail::add_file;
using detail::set_stamp;
}  // namespace

std::string status_descriptor_set() {
  gp::FileDescriptorSet set;
  std::set<std::string> seen;
  add_file(pitsense::Status::descriptor()->file(), seen, set);
  return set.SerializeAsString();
}

std::vector<std::string> encode_status(const msg::DiagnosticArray& diag) {
  std::vector<std::string> out;
  for (const auto& st : diag.status) {
    pitsense::Status s;
    set_stamp(s.mutable_timestamp(), diag.header.stamp);
    s.set_name(st.name);
    s.set_hardware_id(st.hardware_id);
    s.set_level(st.level <= 3 ? static_cast<pitsense::Status::Level>(st.level)
                              : pitsense::Status::ERROR);
    s.set_message(st.message);
    for (const auto& kv : st.values) {
      auto* v = s.add_values();
      v->set_key(kv.key);
      v->set_value(kv.value);
    }
    out.push_back(s.SerializeAsString());
  }
  return out;
}

std::string encode_status(const msg::TimeSyncStatus& ts) {
  pitsense::Status s;
  set_stamp(s.mutable_timestamp(), ts.header.stamp);
  s.set_name(ts.lidar_id.empty() ? "timesync" : "timesync/" + ts.lidar_id);
  s.set_hardware_id("timesync");
  s.set_level(ts.locked ? pitsense::Status::OK : pitsense::Status::WARN);
  s.set_message(ts.reason);
  auto kv = [&](const std::string& k, const std::string& v) {
    auto* e = s.add_values();
    e->set_key(k);
    e->set_value(v);
  };
  kv("locked", ts.locked ? "true" : "false");
  kv("source", std::to_string(ts.source));
  kv("offset_s", std::to_string(ts.offset_s));
  kv("drift_ppm", std::to_string(ts.drift_ppm));
  kv("residual_rms_us", std::to_string(ts.residual_rms_us));
  kv("frames_ok", std::to_string(ts.frames_ok));
  kv("frames_lost", std::to_string(ts.frames_lost));
  return s.SerializeAsString();
}

}  // namespace pitsense::gateway
