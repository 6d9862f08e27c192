#include <gtest/gtest.h>

#include <csignal>

#include "pitsense/launch/restart.hpp"

using namespace pitsense::launch;

namespace {
ExitStatus exited(int code) { return {ExitStatus::Kind::exited, code, 0}; }
ExitStatus signaled(int sig) { return {ExitStatus::Kind::signaled, 0, sig}; }
using A = RestartDecision::Action;
}  // namespace

TEST(Backoff, DoublesFromInitialAndIsCappedAtMax) {
  const Backoff b{.initial_s = 0.5, .max_s = 10.0, .factor = 2.0};
  const double expected[] = {0.5, 1.0, 2.0, 4.0, 8.0, 10.0, 10.0, 10.0};
  for (int k = 0; k < 8; ++k) EXPECT_DOUBLE_EQ(backoff_delay_s(b, k), expected[k]) << "k=" << k;
}

TEST(Backoff, FactorOneGivesAConstantDelay) {
  const Backoff b{.initial_s = 0.25, .max_s = 10.0, .factor = 1.0};
  EXPECT_DOUBLE_EQ(backoff_delay_s(b, 0), 0.25);
  EXPECT_DOUBLE_EQ(backoff_delay_s(b, 50), 0.25);
}

TEST(Backoff, AVeryLongStreakStaysAtTheCap) {
  const Backoff b{.initial_s = 1.0, .max_s = 30.0, .factor = 3.0};
  EXPECT_DOUBLE_EQ(backoff_delay_s(b, 3), 27.0);
  EXPECT_DOUBLE_EQ(backoff_delay_s(b, 1000000), 30.0);
}

TEST(RestartDecision, OnFailureRestartsACrashWithGrowingDelayThenGivesUp) {
  RestartRules r;
  r.policy = RestartPolicy::on_failure;
  r.backoff = {.initial_s = 0.1, .max_s = 0.3, .factor = 2.0};
  r.max_restarts = 3;
  int streak = 0;
  const double delays[] = {0.1, 0.2, 0.3};
  for (double d : delays) {
    auto dec = decide_restart(r, signaled(SIGSEGV), streak, 0.01);
    ASSERT_EQ(dec.action, A::restart);
    EXPECT_DOUBLE_EQ(dec.delay_s, d);
    EXPECT_EQ(dec.streak, streak + 1);
    streak = dec.streak;
  }
  EXPECT_EQ(decide_restart(r, exited(1), streak, 0.01).action, A::failed);
}

TEST(RestartDecision, OnFailureTreatsExitZeroAsDone) {
  RestartRules r;
  r.policy = RestartPolicy::on_failure;
  EXPECT_EQ(decide_restart(r, exited(0), 0, 0.01).action, A::done);
}

TEST(RestartDecision, NeverRestartsAndFailsOnNonZeroExit) {
  RestartRules r;
  r.policy = RestartPolicy::never;
  EXPECT_EQ(decide_restart(r, exited(0), 0, 1).action, A::done);
  EXPECT_EQ(decide_restart(r, exited(2), 0, 1).action, A::failed);
  EXPECT_EQ(decide_restart(r, signaled(SIGABRT), 0, 1).action, A::failed);
}

TEST(RestartDecision, AlwaysRestartsCleanExitsUntilTheStreakIsUsedThenIsDone) {
  RestartRules r;
  r.policy = RestartPolicy::always;
  r.max_restarts = 1;
  EXPECT_EQ(decide_restart(r, exited(0), 0, 0.01).action, A::restart);
  EXPECT_EQ(decide_restart(r, exited(0), 1, 0.01).action, A::done);
  EXPECT_EQ(decide_restart(r, exited(4), 1, 0.01).action, A::failed);
}

TEST(RestartDecision, ALongRunResetsTheStreakAndTheBackoff) {
  RestartRules r;
  r.policy = RestartPolicy::on_failure;
  r.backoff = {.initial_s = 0.5, .max_s = 10.0, .factor = 2.0};
  r.max_restarts = 2;
  r.stable_after_s = 60;
  EXPECT_EQ(decide_restart(r, exited(1), 2, 59.0).action, A::failed);
  auto dec = decide_restart(r, exited(1), 2, 60.0);
  ASSERT_EQ(dec.action, A::restart);
  EXPECT_DOUBLE_EQ(dec.delay_s, 0.5);
  EXPECT_EQ(dec.streak, 1);
}

TEST(RestartDecision, UnlimitedRestartsNeverGiveUp) {
  RestartRules r;
  r.policy = RestartPolicy::on_failure;
  r.max_restarts = -1;
  r.backoff = {.initial_s = 1, .max_s = 5, .factor = 2};
  auto dec = decide_restart(r, exited(1), 100000, 0.0);
  EXPECT_EQ(dec.action, A::restart);
  EXPECT_DOUBLE_EQ(dec.delay_s, 5.0);
}

TEST(RestartDecision, AFailedExecIsNeverRestarted) {
  RestartRules r;
  r.policy = RestartPolicy::always;
  EXPECT_EQ(decide_restart(r, {ExitStatus::Kind::exec_failed, 2, 0}, 0, 0).action, A::failed);
}

TEST(ExitStatus, DescribesCodesAndSignalsByName) {
  EXPECT_EQ(exited(3).describe(), "exit code 3");
  EXPECT_EQ(signaled(SIGSEGV).describe(), "signal 11 (SIGSEGV)");
  EXPECT_EQ(signaled(SIGKILL).describe(), "signal 9 (SIGKILL)");
  EXPECT_TRUE(exited(0).clean());
  EXPECT_FALSE(signaled(SIGTERM).clean());
}

TEST(RestartPolicy, ParsesTheThreeSpellings) {
  RestartPolicy p = RestartPolicy::never;
  EXPECT_TRUE(parse_restart_policy("always", &p));
  EXPECT_EQ(p, RestartPolicy::always);
  EXPECT_TRUE(parse_restart_policy("on-failure", &p));
  EXPECT_EQ(p, RestartPolicy::on_failure);
  EXPECT_FALSE(parse_restart_policy("on_failure", &p));
  EXPECT_STREQ(to_string(RestartPolicy::on_failure), "on-failure");
}
