// Helpers both protobuf translation units share (foxglove.cpp, status.cpp). Header-only and
// free of pitsense/core/result.hpp, which status.cpp must not see (status.hpp says why).
#pragma once

#include <google/protobuf/descriptor.h>
#include <google/protobuf/descriptor.pb.h>
#include <google/protobuf/timestamp.pb.h>

#include <cstdint>
#include <set>
#include <string>

#include "pitsense/core/time.hpp"

namespace pitsense::gateway::detail {

/// google.protobuf.Timestamp of a UTC time (nanos in [0, 1e9) also before 1970).
inline void set_stamp(google::protobuf::Timestamp* t, UtcTime stamp) {
  int64_t s = stamp.ns / 1'000'000'000;
  int64_t n = stamp.ns % 1'000'000'000;
  if (n < 0) {
    n += 1'000'000'000;
    s -= 1;
  }
  t->set_seconds(s);
  t->set_nanos(static_cast<int32_t>(n));
}

/// Appends f and its dependencies to `set`, dependencies first (as protoc --include_imports
/// writes them), each file once.
inline void add_file(const google::protobuf::FileDescriptor* f, std::set<std::string>& seen,
                     google::protobuf::FileDescriptorSet& set) {
  if (!seen.insert(f->name()).second) return;
  for (int i = 0; i < f->dependency_count(); ++i) add_file(f->dependency(i), seen, set);
  f->CopyTo(set.add_file());
}

}  // namespace pitsense::gateway::detail
