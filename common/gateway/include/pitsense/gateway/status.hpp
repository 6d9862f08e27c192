// Status and diagnostics -> pitsense.Status (idl/proto/pitsense/Status.proto), serialized.
// A header of its own, free of pitsense/core/result.hpp: the generated C++ class
// pitsense::Status (package pitsense) and the alias pitsense::Status = Result<Ok> cannot meet
// in one translation unit, so the code that touches the generated class (src/status.cpp, its
// test) sees only this header and msgs.hpp.
#pragma once

#include <string>
#include <vector>

#include "pitsense/msgs/msgs.hpp"

namespace pitsense::gateway {

/// One pitsense.Status per DiagnosticStatus of the array, stamped with the array's stamp;
/// level as in diagnostic_msgs (a level beyond STALE becomes ERROR).
[[nodiscard]] std::vector<std::string> encode_status(const msg::DiagnosticArray& diag);
/// name "timesync" (or "timesync/<lidar>"), level OK when locked, else WARN; message = reason.
[[nodiscard]] std::string encode_status(const msg::TimeSyncStatus& ts);
/// The serialized FileDescriptorSet of pitsense.Status (its file and imports).
[[nodiscard]] std::string status_descriptor_set();

}  // namespace pitsense::gateway
