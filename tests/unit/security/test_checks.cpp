// Known-answer tests of the pure DDS Security start-up checks (common/security).
#include "pitsense/security/checks.hpp"

#include <gtest/gtest.h>

using namespace pitsense;
using namespace pitsense::security;

namespace {
constexpr int64_t kDay = 86400LL * 1'000'000'000;
UtcTime at(const char* s) { return parse_xsd_datetime(s).value(); }
}  // namespace

TEST(SecurityDates, XsdDateTimeKnownAnswers) {
  // 2026-12-22T00:00:00Z = 56 * 365 + 14 leap days (1972..2024) + 355 = 20809 days after 1970-01-01.
  EXPECT_EQ(at("2026-12-22T00:00:00").ns, 20809LL * kDay);
  EXPECT_EQ(at("2026-12-22T00:00:00Z").ns, 20809LL * kDay);
  EXPECT_EQ(at("1970-01-01T00:00:01").ns, 1'000'000'000LL);
  EXPECT_EQ(at("1970-01-01T00:00:00.25").ns, 250'000'000LL);
  // an offset: 10:00+10:00 is midnight UTC
  EXPECT_EQ(at("2026-12-22T10:00:00+10:00").ns, 20809LL * kDay);
  EXPECT_EQ(at("2026-12-21T23:30:00-00:30").ns, 20809LL * kDay);
  EXPECT_EQ(at("2028-02-29T00:00:00").ns - at("2028-02-28T00:00:00").ns, kDay);  // leap year
  EXPECT_EQ(at("2027-03-01T00:00:00").ns - at("2027-02-28T00:00:00").ns, kDay);
}

TEST(SecurityDates, XsdDateTimeRejectsBadText) {
  for (const char* bad : {"", "2026-12-22", "2026-12-22 00:00:00", "2026-13-01T00:00:00",
                          "2027-02-29T00:00:00", "2026-04-31T00:00:00", "2026-12-22T24:00:00",
                          "2026-12-22T00:00:00X", "2026-12-22T00:00:00+1000", "20x6-12-22T00:00:00"}) {
    auto r = parse_xsd_datetime(bad);
    EXPECT_FALSE(r.ok()) << bad;
    if (!r.ok()) {
      EXPECT_EQ(r.error().code, "bad_datetime");
    }
  }
}

TEST(SecurityValidity, ErrorOutsideWarnWithinThirtyDays) {
  const UtcTime nb = at("2026-01-01T00:00:00"), na = at("2027-01-01T00:00:00");
  EXPECT_EQ(check_validity("cert", nb, na, at("2026-06-01T00:00:00")).level, Level::kOk);
  // 30 days + 1 s before the end: still ok; 30 days - 1 s: warn; the instant after: error.
  EXPECT_EQ(check_validity("cert", nb, na, na - Duration{30 * kDay + 1'000'000'000}).level, Level::kOk);
  auto w = check_validity("cert", nb, na, na - Duration{30 * kDay - 1'000'000'000});
  EXPECT_EQ(w.level, Level::kWarn);
  EXPECT_EQ(w.code, "expires_soon");
  EXPECT_NE(w.message.find("in 29.9 days"), std::string::npos) << w.message;
  EXPECT_EQ(check_validity("cert", nb, na, na).level, Level::kWarn);  // the last valid instant
  auto e = check_validity("identity certificate x.pem", nb, na, na + Duration{1});
  EXPECT_EQ(e.level, Level::kError);
  EXPECT_EQ(e.code, "expired");
  EXPECT_NE(e.message.find("identity certificate x.pem expired at 2027-01-01T00:00:00"), std::string::npos)
      << e.message;
  auto n = check_validity("cert", nb, na, nb - Duration{1});
  EXPECT_EQ(n.level, Level::kError);
  EXPECT_EQ(n.code, "not_yet_valid");
  // a custom horizon
  EXPECT_EQ(check_validity("cert", nb, na, na - Duration{2 * kDay}, Duration{kDay}).level, Level::kOk);
}

TEST(SecurityKeyMode, OwnerOnly) {
  EXPECT_EQ(check_key_mode("k", 0600).level, Level::kOk);
  EXPECT_EQ(check_key_mode("k", 0400).level, Level::kOk);
  EXPECT_EQ(check_key_mode("k", 0100600).level, Level::kOk);  // st_mode with S_IFREG
  for (uint32_t m : {0640u, 0604u, 0644u, 0660u, 0610u, 0601u, 0602u, 0620u, 0777u}) {
    auto f = check_key_mode("/etc/k.pem", m);
    EXPECT_EQ(f.level, Level::kError) << std::oct << m;
    EXPECT_EQ(f.code, "key_exposed");
  }
  auto f = check_key_mode("/etc/k.pem", 0644);
  EXPECT_NE(f.message.find("mode 0644"), std::string::npos) << f.message;
  EXPECT_NE(f.message.find("chmod 600 /etc/k.pem"), std::string::npos) << f.message;
  EXPECT_EQ(check_key_mode("k", 0200).code, "key_unreadable");
  EXPECT_EQ(check_key_mode("k", 0).code, "key_unreadable");
}

TEST(SecurityPermissions, GrantsAndDates) {
  const std::string xml = R"(<dds><permissions>
    <!-- <grant name="old"><subject_name>CN=old</subject_name></grant> -->
    <grant name="a"><subject_name> C=AU, O=pitsense, CN=assembler.compute </subject_name>
      <validity><not_before>2026-12-22T00:00:00</not_before><not_after>2027-12-22T00:00:00</not_after></validity>
      <allow_rule/><default>DENY</default></grant>
    <grant name="b"><subject_name>CN=b</subject_name>
      <validity><not_before>2026-01-01T00:00:00Z</not_before><not_after>2026-02-01T00:00:00Z</not_after></validity>
    </grant></permissions></dds>)";
  auto g = permissions_grants(xml);
  ASSERT_TRUE(g.ok()) << g.error().message;
  ASSERT_EQ(g->size(), 2u);
  EXPECT_EQ((*g)[0].subject, "C=AU, O=pitsense, CN=assembler.compute");
  EXPECT_EQ((*g)[0].not_before.ns, 20809LL * kDay);
  EXPECT_EQ((*g)[0].not_after.ns, (20809LL + 365) * kDay);
  EXPECT_EQ((*g)[1].not_after - (*g)[1].not_before, Duration{31 * kDay});
  EXPECT_FALSE(permissions_grants("<dds><permissions></permissions></dds>").ok());
  EXPECT_FALSE(permissions_grants("<grant><subject_name>x</subject_name></grant>").ok());  // no validity
  auto bad = permissions_grants(
      "<grant><subject_name>x</subject_name><validity><not_before>2026-02-30T00:00:00</not_before>"
      "<not_after>2027-01-01T00:00:00</not_after></validity></grant>");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("not_before"), std::string::npos);
}

TEST(SecuritySubject, RdnSetComparison) {
  EXPECT_TRUE(same_subject("C=AU, O=pitsense, CN=a.b", "CN=a.b,O=pitsense,C=AU"));
  EXPECT_TRUE(same_subject("CN = a.b , O=pitsense,C=AU", "C=AU,O=pitsense,CN=a.b"));
  EXPECT_FALSE(same_subject("C=AU, O=pitsense, CN=a.b", "C=AU, O=pitsense, CN=a.c"));
  EXPECT_FALSE(same_subject("C=AU, O=pitsense, CN=a.b", "C=AU, O=pitsense"));
  EXPECT_FALSE(same_subject("", ""));
}

TEST(SecurityIdentity, NamesFromParticipants) {
  EXPECT_EQ(default_identity("pitsense-assembler"), "assembler");
  EXPECT_EQ(default_identity("probe"), "probe");
  EXPECT_TRUE(valid_identity_name("assembler"));
  EXPECT_TRUE(valid_identity_name("bench_pub-2.x"));
  for (const char* bad : {"", ".", "..", "a/b", "a b", "../x"}) EXPECT_FALSE(valid_identity_name(bad)) << bad;
}
