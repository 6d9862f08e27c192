// The field lists of pitsense/msgs/fields.hpp, which both bus backends walk: every msgs struct
// lists each of its fields once, in declaration order, and a list that misses a field is caught.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <string>
#include <tuple>
#include <typeinfo>
#include <vector>

#include "pitsense/msgs/fields.hpp"

namespace fieldtest {
struct Empty {};
struct Four {
  int a = 0;
  std::string b;
  std::array<double, 3> c{};
  std::vector<int> d;
};
struct Nested {
  Four four;
  pitsense::UtcTime t;
};
// A list that forgets field b: the static_assert of PITSENSE_FIELDS would refuse it.
struct Two {
  int a = 0;
  int b = 0;
};
constexpr auto fields(std::type_identity<Two>) { return std::tuple{PITSENSE_FIELD(a)}; }
// A class with accessor functions (as fastddsgen generates): the same accessor reads it.
class Accessors {
 public:
  int& a() { return a_; }

 private:
  int a_ = 7;
};
}  // namespace fieldtest

namespace pitsense::msg {
namespace {

TEST(BusFields, FieldCountCountsAggregateMembersOnce) {
  EXPECT_EQ(field_count<fieldtest::Empty>(), 0u);
  EXPECT_EQ(field_count<fieldtest::Four>(), 4u);    // std::array and std::vector count once
  EXPECT_EQ(field_count<fieldtest::Nested>(), 2u);  // a struct member counts once
  EXPECT_EQ(field_count<Quaternion>(), 4u);
  EXPECT_EQ(field_count<PointCloud2>(), 9u);
  EXPECT_EQ(field_count<TimeSyncStatus>(), 15u);
}

TEST(BusFields, AListThatMissesAFieldIsDetected) {
  static_assert(Mapped<fieldtest::Two>);
  EXPECT_EQ(field_count<fieldtest::Two>(), 2u);
  EXPECT_EQ(mapped_count<fieldtest::Two>(), 1u);  // PITSENSE_FIELDS static_asserts equality
}

TEST(BusFields, AccessorReadsADataMemberAndAnAccessorFunction) {
  auto get_a = PITSENSE_FIELD(a);
  fieldtest::Two two{3, 4};
  fieldtest::Accessors acc;
  EXPECT_EQ(get_a(two), 3);
  EXPECT_EQ(get_a(acc), 7);
  get_a(acc) = 9;  // a reference, writable
  EXPECT_EQ(get_a(acc), 9);
}

/// Every field once, in declaration order: the addresses the accessors return rise strictly,
/// and there are as many as the struct has fields.
template <class T>
void expect_each_field_once_in_order(const char* name) {
  T t{};
  std::vector<uintptr_t> at;
  for_each_field<T>([&](auto f) { at.push_back(reinterpret_cast<uintptr_t>(&f(t))); });
  ASSERT_EQ(at.size(), field_count<T>()) << name;
  for (size_t i = 0; i < at.size(); ++i) {
    EXPECT_GE(at[i], reinterpret_cast<uintptr_t>(&t)) << name << " field " << i;
    EXPECT_LT(at[i], reinterpret_cast<uintptr_t>(&t) + sizeof(T)) << name << " field " << i;
    if (i > 0) {
      EXPECT_GT(at[i], at[i - 1]) << name << " field " << i << " out of order or twice";
    }
  }
}

template <class... T>
void expect_all() {
  (expect_each_field_once_in_order<T>(typeid(T).name()), ...);
}

TEST(BusFields, EveryMessageListsEachFieldOnceInDeclarationOrder) {
  expect_all<Header, Vector3, Point, Quaternion, Pose, PoseWithCovariance,
             PoseWithCovarianceStamped, Twist, TwistWithCovariance, Transform, TransformStamped,
             TFMessage, Odometry, NavSatStatus, NavSatFix, Imu, LaserScan, PointField, PointCloud2,
             KeyValue, DiagnosticStatus, DiagnosticArray, EchoChannel, ScanFrame, TimeSyncStatus>();
}

}  // namespace
}  // namespace pitsense::msg
