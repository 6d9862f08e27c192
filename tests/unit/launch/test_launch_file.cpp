#include <gtest/gtest.h>

#include <string>

#include "pitsense/launch/launch_file.hpp"

using namespace pitsense::launch;

namespace {

const char* kGood = R"(
env: {PITSENSE_DDS: cyclone, DOMAIN: 7}
processes:
  - name: timesync
    command: pitsense-timesync
    args: [--config, deploy/config/timesync.yaml]
    env: {}
    restart: on-failure
    restart_backoff_s: {initial: 0.5, max: 10}
    max_restarts: 5
    stop_timeout_s: 5
    ready_delay_s: 0.2
  - name: pose
    command: /opt/pitsense/bin/pitsense-pose
    config: deploy/config/pose.yaml
    env: {PITSENSE_DDS: fastdds}
    restart: always
    restart_backoff_s: {initial: 1, max: 4, factor: 3}
    max_restarts: -1
    stable_after_s: 120
  - name: sim.1
    command: pitsense-sim
)";

// Parses `yaml` and returns its single error line (fails the test if there is not exactly one).
std::string only_error(const std::string& yaml) {
  auto lf = parse_launch_file(yaml, "bad.yaml");
  EXPECT_FALSE(lf.ok());
  if (lf.ok()) return "";
  const std::string& m = lf.error().message;
  EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  return m;
}

std::string one_process(const std::string& extra) {
  return "processes:\n  - name: a\n    command: a-bin\n" + extra;
}

}  // namespace

TEST(LaunchFile, ParsesEveryKeyOfAGoodFile) {
  auto lf = parse_launch_file(kGood, "good.yaml");
  ASSERT_TRUE(lf.ok()) << lf.error().message;
  EXPECT_EQ(lf->file, "good.yaml");
  EXPECT_EQ(lf->env.at("PITSENSE_DDS"), "cyclone");
  EXPECT_EQ(lf->env.at("DOMAIN"), "7");
  ASSERT_EQ(lf->processes.size(), 3u);

  const ProcessSpec& t = lf->processes[0];
  EXPECT_EQ(t.name, "timesync");
  EXPECT_EQ(t.command, "pitsense-timesync");
  EXPECT_EQ(t.args, (std::vector<std::string>{"--config", "deploy/config/timesync.yaml"}));
  EXPECT_TRUE(t.env.empty());
  EXPECT_EQ(t.restart.policy, RestartPolicy::on_failure);
  EXPECT_DOUBLE_EQ(t.restart.backoff.initial_s, 0.5);
  EXPECT_DOUBLE_EQ(t.restart.backoff.max_s, 10.0);
  EXPECT_DOUBLE_EQ(t.restart.backoff.factor, 2.0);
  EXPECT_EQ(t.restart.max_restarts, 5);
  EXPECT_DOUBLE_EQ(t.stop_timeout_s, 5.0);
  EXPECT_DOUBLE_EQ(t.ready_delay_s, 0.2);

  const ProcessSpec& p = lf->processes[1];
  EXPECT_EQ(p.args, (std::vector<std::string>{"--config", "deploy/config/pose.yaml"}));
  EXPECT_EQ(p.restart.policy, RestartPolicy::always);
  EXPECT_DOUBLE_EQ(p.restart.backoff.factor, 3.0);
  EXPECT_EQ(p.restart.max_restarts, -1);
  EXPECT_DOUBLE_EQ(p.restart.stable_after_s, 120.0);
  EXPECT_EQ(merged_env(*lf, p).at("PITSENSE_DDS"), "fastdds");
  EXPECT_EQ(merged_env(*lf, p).at("DOMAIN"), "7");
}

TEST(LaunchFile, OmittedKeysTakeTheProcessSpecDefaults) {
  auto lf = parse_launch_file(one_process(""), "min.yaml");
  ASSERT_TRUE(lf.ok()) << lf.error().message;
  const ProcessSpec d;
  const ProcessSpec& s = lf->processes[0];
  EXPECT_TRUE(s.args.empty());
  EXPECT_EQ(s.restart.policy, d.restart.policy);
  EXPECT_EQ(s.restart.max_restarts, d.restart.max_restarts);
  EXPECT_DOUBLE_EQ(s.restart.backoff.initial_s, d.restart.backoff.initial_s);
  EXPECT_DOUBLE_EQ(s.stop_timeout_s, d.stop_timeout_s);
  EXPECT_DOUBLE_EQ(s.ready_delay_s, d.ready_delay_s);
}

TEST(LaunchFile, UnknownTopLevelKeyIsAnError) {
  EXPECT_EQ(only_error(one_process("") + "procs: []\n"), "bad.yaml:procs: unknown key");
}

TEST(LaunchFile, UnknownProcessKeyIsAnError) {
  EXPECT_EQ(only_error(one_process("    restarts: 3\n")), "bad.yaml:processes[0].restarts: unknown key");
}

TEST(LaunchFile, UnknownBackoffKeyIsAnError) {
  EXPECT_EQ(only_error(one_process("    restart_backoff_s: {initial: 1, maximum: 3}\n")),
            "bad.yaml:processes[0].restart_backoff_s.maximum: unknown key");
}

TEST(LaunchFile, MissingProcessesIsAnError) {
  EXPECT_EQ(only_error("env: {}\n"), "bad.yaml:processes: missing required key");
}

TEST(LaunchFile, EmptyProcessListIsAnError) {
  EXPECT_EQ(only_error("processes: []\n"), "bad.yaml:processes: must list at least one process");
}

TEST(LaunchFile, MissingNameAndCommandAreErrors) {
  auto lf = parse_launch_file("processes:\n  - {args: [x]}\n", "bad.yaml");
  ASSERT_FALSE(lf.ok());
  EXPECT_EQ(lf.error().message,
            "bad.yaml:processes[0].name: missing required key\n"
            "bad.yaml:processes[0].command: missing required key");
}

TEST(LaunchFile, BadRestartPolicyIsAnError) {
  EXPECT_EQ(only_error(one_process("    restart: sometimes\n")),
            "bad.yaml:processes[0].restart: 'sometimes' is not one of: never, on-failure, always");
}

TEST(LaunchFile, NegativeStopTimeoutIsAnError) {
  EXPECT_EQ(only_error(one_process("    stop_timeout_s: -1\n")),
            "bad.yaml:processes[0].stop_timeout_s: value -1 out of range [0.01, 3600]");
}

TEST(LaunchFile, NonNumericReadyDelayIsAnError) {
  EXPECT_EQ(only_error(one_process("    ready_delay_s: soon\n")),
            "bad.yaml:processes[0].ready_delay_s: expected a number, got 'soon'");
}

TEST(LaunchFile, MaxRestartsBelowMinusOneIsAnError) {
  EXPECT_EQ(only_error(one_process("    max_restarts: -2\n")),
            "bad.yaml:processes[0].max_restarts: value -2 out of range [-1, 1e+06]");
}

TEST(LaunchFile, BackoffMaxBelowInitialIsAnError) {
  EXPECT_EQ(only_error(one_process("    restart_backoff_s: {initial: 5, max: 1}\n")),
            "bad.yaml:processes[0].restart_backoff_s.max: must be >= initial");
}

TEST(LaunchFile, BackoffFactorBelowOneIsAnError) {
  EXPECT_EQ(only_error(one_process("    restart_backoff_s: {factor: 0.5}\n")),
            "bad.yaml:processes[0].restart_backoff_s.factor: value 0.5 out of range [1, 100]");
}

TEST(LaunchFile, ArgsMustBeAListOfStrings) {
  EXPECT_EQ(only_error(one_process("    args: --verbose\n")),
            "bad.yaml:processes[0].args: expected a list of strings");
  EXPECT_EQ(only_error(one_process("    args: [a, {b: 1}]\n")),
            "bad.yaml:processes[0].args[1]: expected a string");
}

TEST(LaunchFile, EnvMustBeAMapWithValidNames) {
  EXPECT_EQ(only_error(one_process("    env: [A=1]\n")),
            "bad.yaml:processes[0].env: expected a map of NAME: value");
  EXPECT_EQ(only_error(one_process("    env: {1BAD: x}\n")),
            "bad.yaml:processes[0].env.1BAD: not a valid environment variable name "
            "([A-Za-z_][A-Za-z0-9_]*)");
  EXPECT_EQ(only_error("env: {A: [1]}\n" + one_process("")), "bad.yaml:env.A: expected a string value");
}

TEST(LaunchFile, DuplicateNamesAreAnError) {
  EXPECT_EQ(only_error(one_process("  - name: a\n    command: other\n")),
            "bad.yaml:processes[1].name: duplicate name 'a' (first used at processes[0])");
}

TEST(LaunchFile, NamesWithSlashesOrSpacesAreRejected) {
  EXPECT_EQ(only_error("processes:\n  - name: a/b\n    command: x\n"),
            "bad.yaml:processes[0].name: 'a/b' must be 1-64 characters of [A-Za-z0-9_.-]");
}

TEST(LaunchFile, ReportsEveryProblemAtOnce) {
  auto lf = parse_launch_file(
      "bogus: 1\nprocesses:\n  - name: a\n    command: x\n    stop_timeout_s: 0\n"
      "  - name: b\n    restart: maybe\n",
      "bad.yaml");
  ASSERT_FALSE(lf.ok());
  EXPECT_EQ(lf.error().message,
            "bad.yaml:processes[0].stop_timeout_s: value 0 out of range [0.01, 3600]\n"
            "bad.yaml:processes[1].command: missing required key\n"
            "bad.yaml:processes[1].restart: 'maybe' is not one of: never, on-failure, always\n"
            "bad.yaml:bogus: unknown key");
}

TEST(LaunchFile, YamlSyntaxErrorNamesTheFileAndLine) {
  auto lf = parse_launch_file("processes:\n  - name: [a\n", "broken.yaml");
  ASSERT_FALSE(lf.ok());
  EXPECT_EQ(lf.error().message.rfind("broken.yaml:", 0), 0u) << lf.error().message;
}

TEST(LaunchFile, TheShippedLaunchFilesParse) {
  for (const char* f : {"pipeline.yaml", "sim-pipeline.yaml"}) {
    auto lf = load_launch_file(std::string(PITSENSE_SOURCE_DIR) + "/deploy/launch/" + f);
    ASSERT_TRUE(lf.ok()) << lf.error().message;
    EXPECT_GE(lf->processes.size(), 4u) << f;
  }
}
