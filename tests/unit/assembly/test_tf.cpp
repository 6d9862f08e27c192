// /tf_static and /tf contents (known answers): the mounts of deploy/config/assembler.yaml as
// base_link -> lidar_<id> transforms, and the pose's site -> base_link transform.
#include <gtest/gtest.h>

#include <cmath>

#include "pitsense/assembly/geometry.hpp"
#include "pitsense/geo/pose_solver.hpp"

using namespace pitsense;

namespace {
Eigen::Quaterniond q_of(const msg::Quaternion& q) { return {q.w, q.x, q.y, q.z}; }
}  // namespace

TEST(TfStatic, ShippedMountsKnownAnswer) {
  // deploy/config/assembler.yaml: xyz [0, 0, 2], rpy [90, 0, +-45] (R = Rz(yaw) Ry(pitch)
  // Rx(roll)).
  std::vector<assembly::LidarMount> mounts(2);
  mounts[0].id = "left";
  mounts[0].base_to_lidar = assembly::extrinsic_from_xyz_rpy({0, 0, 2}, {90, 0, 45});
  mounts[1].id = "right";
  mounts[1].base_to_lidar = assembly::extrinsic_from_xyz_rpy({0, 0, 2}, {90, 0, -45});
  const auto tf = assembly::mount_transforms(mounts, "base_link", UtcTime{0});
  ASSERT_EQ(tf.transforms.size(), 2u);
  // q = qz(yaw) * qx(90 deg): w = cos(yaw/2) cos45, x = cos(yaw/2) sin45, y = sin(yaw/2) sin45,
  // z = sin(yaw/2) cos45; cos 22.5 deg = 0.9238795325, sin 22.5 deg = 0.3826834324.
  const double a = 0.9238795325112867 * std::sqrt(0.5), b = 0.3826834323650898 * std::sqrt(0.5);
  const auto& l = tf.transforms[0];
  EXPECT_EQ(l.header.frame_id, "base_link");
  EXPECT_EQ(l.child_frame_id, "lidar_left");  // = ScanFrame/LaserScan frame_id (timesync)
  EXPECT_EQ(l.header.stamp.ns, 0);
  EXPECT_DOUBLE_EQ(l.transform.translation.x, 0.0);
  EXPECT_DOUBLE_EQ(l.transform.translation.z, 2.0);
  EXPECT_NEAR(l.transform.rotation.w, a, 1e-12);
  EXPECT_NEAR(l.transform.rotation.x, a, 1e-12);
  EXPECT_NEAR(l.transform.rotation.y, b, 1e-12);
  EXPECT_NEAR(l.transform.rotation.z, b, 1e-12);
  const auto& r = tf.transforms[1];
  EXPECT_EQ(r.child_frame_id, "lidar_right");
  EXPECT_NEAR(r.transform.rotation.w, a, 1e-12);
  EXPECT_NEAR(r.transform.rotation.x, a, 1e-12);
  EXPECT_NEAR(r.transform.rotation.y, -b, 1e-12);
  EXPECT_NEAR(r.transform.rotation.z, -b, 1e-12);
  // tf2 semantics: the transform maps lidar points into base_link, as the assembler does: the
  // centre beam (lidar x) of the left scanner points along yaw +45 deg, and lidar y (the
  // scan plane's second axis) straight up.
  const Eigen::Quaterniond q = q_of(l.transform.rotation);
  EXPECT_NEAR(
      (q * Eigen::Vector3d::UnitX() - Eigen::Vector3d(std::sqrt(0.5), std::sqrt(0.5), 0)).norm(), 0,
      1e-12);
  EXPECT_NEAR((q * Eigen::Vector3d::UnitY() - Eigen::Vector3d::UnitZ()).norm(), 0, 1e-12);
  const Eigen::Vector3d p_lidar(3, -1, 0.5);
  const Eigen::Vector3d via_tf = q * p_lidar + Eigen::Vector3d(0, 0, 2);
  EXPECT_NEAR((via_tf - mounts[0].base_to_lidar * p_lidar).norm(), 0, 1e-12);
}

TEST(TfStatic, RotationIsCanonicalUnitQuaternion) {
  // A mount whose Eigen quaternion comes out with w < 0 is flipped to w >= 0 (same rotation).
  std::vector<assembly::LidarMount> m(1);
  m[0].id = "x";
  m[0].base_to_lidar = assembly::extrinsic_from_xyz_rpy({1, 2, 3}, {0, 0, 270});
  const auto t = assembly::mount_transforms(m, "base_link", UtcTime{5}).transforms.at(0);
  const auto& q = t.transform.rotation;
  EXPECT_GE(q.w, 0.0);
  EXPECT_NEAR(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w, 1.0, 1e-12);
  EXPECT_NEAR(q.w, std::sqrt(0.5), 1e-12);  // yaw 270 = yaw -90: (cos 45, 0, 0, -sin 45)
  EXPECT_NEAR(q.z, -std::sin(M_PI / 4), 1e-12);
  EXPECT_EQ(t.header.stamp.ns, 5);
  EXPECT_DOUBLE_EQ(t.transform.translation.y, 2.0);
}

TEST(Tf, PoseGivesSiteToBaseLink) {
  geo::SitePose p;
  p.t = UtcTime{1'700'000'000'123'000'000};
  p.position_m = {10.5, -3.25, 1.0};
  p.rotation = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  p.status = geo::PoseStatus::kValid;
  const auto o = geo::to_odometry(p);
  const auto tf = geo::to_tf(o);
  ASSERT_EQ(tf.transforms.size(), 1u);
  const auto& t = tf.transforms[0];
  EXPECT_EQ(t.header.frame_id, "site");  // = the clouds' frame_id (assembler output.frame_id)
  EXPECT_EQ(t.child_frame_id, "base_link");
  EXPECT_EQ(t.header.stamp.ns, 1'700'000'000'123'000'000);
  EXPECT_DOUBLE_EQ(t.transform.translation.x, 10.5);
  EXPECT_DOUBLE_EQ(t.transform.translation.y, -3.25);
  EXPECT_DOUBLE_EQ(t.transform.translation.z, 1.0);
  EXPECT_NEAR(t.transform.rotation.w, std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(t.transform.rotation.z, std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(t.transform.rotation.x, 0, 1e-12);
}
