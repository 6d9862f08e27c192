// PCD files (binary, PCL's format) for clouds on the bus' PointCloud2 layout. Implemented with
// PCL's reader and writer (the only place PCL is linked outside benchmarks and reference tests).
#pragma once

#include <string>

#include "pitsense/core/result.hpp"
#include "pitsense/msgs/msgs.hpp"

namespace pitsense::io {

/// Writes every field of `cloud` as a binary PCD; the origin/orientation header is identity.
Status write_pcd(const std::string& path, const msg::PointCloud2& cloud);
/// Reads an ASCII, binary or binary_compressed PCD into the PointCloud2 layout.
Result<msg::PointCloud2> read_pcd(const std::string& path);

}  // namespace pitsense::io
