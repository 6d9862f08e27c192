#include "pitsense/io/pcd.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>

namespace pitsense::io {

Status write_pcd(const std::string& path, const msg::PointCloud2& cloud) {
  if (cloud.data.size() != static_cast<size_t>(cloud.row_step) * cloud.height ||
      cloud.row_step != cloud.point_step * cloud.width) {
    return make_error("bad_cloud", "PointCloud2 size mismatch: data " +
                                       std::to_string(cloud.data.size()) + " bytes, expected " +
                                       std::to_string(cloud.row_step * cloud.height),
                      path);
  }
  pcl::PCLPointCloud2 pc;
  pc.header.frame_id = cloud.header.frame_id;
  pc.header.stamp = static_cast<std::uint64_t>(cloud.header.stamp.ns / 1000);  // PCL: µs
  pc.height = cloud.height;
  pc.width = cloud.width;
  pc.is_bigendian = cloud.is_bigendian;
  pc.point_step = cloud.point_step;
  pc.row_step = cloud.row_step;
  pc.is_dense = cloud.is_dense;
  pc.data = cloud.data;
  for (const auto& f : cloud.fields) {
    pcl::PCLPointField pf;
    pf.name = f.name;
    pf.offset = f.offset;
    pf.datatype = f.datatype;
    pf.count = f.count;
    pc.fields.push_back(pf);
  }
  pcl::PCDWriter writer;
  if (writer.writeBinary(path, pc) != 0) {
    return make_error("write_failed", "cannot write PCD file", path);
  }
  return Ok{};
}

Result<msg::PointCloud2> read_pcd(const std::string& path) {
  pcl::PCLPointCloud2 pc;
  pcl::PCDReader reader;
  if (reader.read(path, pc) != 0) {
    return make_error("read_failed", "cannot read PCD file", path);
  }
  msg::PointCloud2 out;
  out.header.frame_id = pc.header.frame_id.empty() ? "site" : pc.header.frame_id;
  out.header.stamp = UtcTime{static_cast<int64_t>(pc.header.stamp) * 1000};
  out.height = pc.height;
  out.width = pc.width;
  out.is_bigendian = pc.is_bigendian != 0;
  out.point_step = pc.point_step;
  out.row_step = pc.row_step;
  out.is_dense = pc.is_dense != 0;
  out.data = std::move(pc.data);
  for (const auto& f : pc.fields) {
    out.fields.push_back(msg::PointField{f.name, f.offset, f.datatype, f.count});
  }
  return out;
}

}  // namespace pitsense::io
