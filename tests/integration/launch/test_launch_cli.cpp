// pitsense-launch end to end (through the `pitsense` dispatcher) and the dispatcher itself.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>

#include "test_util.hpp"

using namespace launch_test;

namespace {

const std::string kBin = PITSENSE_BIN_DIR;
const std::string kPitsense = kBin + "/pitsense";

std::string proc_yaml(const std::string& name, const std::string& rec, const std::string& extra_args,
                      const std::string& extra_keys = "") {
  return "  - name: " + name + "\n    command: " LAUNCH_TEST_CHILD "\n    args: [--name, " + name +
         ", --record, " + rec + extra_args + "]\n    stop_timeout_s: 2\n" + extra_keys;
}

}  // namespace

TEST(LaunchCli, SupervisesTheFileAndStopsInReverseOrderOnSigterm) {
  const std::string dir = temp_dir("cli");
  const std::string rec = dir + "/record.txt";
  const std::string file = dir + "/three.yaml";
  write_text(file, "env: {TEST_CHILD_ECHO: from-launch-file}\nprocesses:\n" +
                       proc_yaml("alpha", rec, ", --print, 2", "    ready_delay_s: 0.05\n") +
                       proc_yaml("beta", rec, "") + proc_yaml("gamma", rec, ""));
  Proc p = spawn({kPitsense, "launch", "--log-dir", dir + "/logs", file}, dir);
  ASSERT_TRUE(eventually([&] { return records_of(rec, "start").size() == 3; }, 5)) << slurp(p.err);
  std::vector<int> pids;
  for (const auto& r : records_of(rec, "start")) pids.push_back(r.pid);
  ::kill(p.pid, SIGTERM);
  const int st = wait_proc(p, 10);
  ASSERT_TRUE(WIFEXITED(st)) << st;
  EXPECT_EQ(WEXITSTATUS(st), 0) << slurp(p.err);
  const auto terms = records_of(rec, "term");
  ASSERT_EQ(terms.size(), 3u);
  EXPECT_EQ(terms[0].name, "gamma");
  EXPECT_EQ(terms[1].name, "beta");
  EXPECT_EQ(terms[2].name, "alpha");
  for (int pid : pids) EXPECT_FALSE(pid_alive(pid)) << pid;
  const std::string out = slurp(p.out);
  EXPECT_NE(out.find("[alpha] line 0\n[alpha] line 1\n"), std::string::npos) << out;
  EXPECT_NE(out.find("[alpha] env from-launch-file\n"), std::string::npos) << out;
  EXPECT_NE(out.find("[launch] received SIGTERM: stopping in reverse order"), std::string::npos) << out;
  EXPECT_NE(slurp(dir + "/logs/alpha.log").find("line 1\n"), std::string::npos);
}

TEST(LaunchCli, ExitsOneNamingTheProcessThatFailedPermanentlyAndHow) {
  const std::string dir = temp_dir("fail");
  const std::string rec = dir + "/record.txt";
  const std::string file = dir + "/crash.yaml";
  write_text(file, "processes:\n" + proc_yaml("steady", rec, "") +
                       proc_yaml("crasher", rec, ", --crash, segv, --after-ms, 10",
                                 "    restart: on-failure\n    max_restarts: 2\n"
                                 "    restart_backoff_s: {initial: 0.05, max: 0.1}\n"));
  Proc p = spawn({kBin + "/pitsense-launch", file}, dir);
  const int st = wait_proc(p, 10);
  ASSERT_TRUE(WIFEXITED(st)) << st;
  EXPECT_EQ(WEXITSTATUS(st), 1);
  EXPECT_NE(slurp(p.err).find("crasher failed permanently: signal 11 (SIGSEGV) after 2 restarts"),
            std::string::npos)
      << slurp(p.err);
  const auto starts = records_of(rec, "start");
  int crasher_starts = 0;
  for (const auto& r : starts) {
    crasher_starts += r.name == "crasher";
    EXPECT_FALSE(pid_alive(r.pid)) << r.name << " " << r.pid;
  }
  EXPECT_EQ(crasher_starts, 3);
}

TEST(LaunchCli, ExitsThreeWhenAProcessHadToBeKilledOnStop) {
  const std::string dir = temp_dir("kill");
  const std::string rec = dir + "/record.txt";
  const std::string file = dir + "/stubborn.yaml";
  write_text(file, "processes:\n  - name: stubborn\n    command: " LAUNCH_TEST_CHILD
                   "\n    args: [--name, stubborn, --record, " + rec + ", --ignore-term]\n"
                   "    stop_timeout_s: 0.2\n");
  Proc p = spawn({kBin + "/pitsense-launch", file}, dir);
  ASSERT_TRUE(eventually([&] { return records_of(rec, "start").size() == 1; }, 5)) << slurp(p.err);
  const int pid = records_of(rec, "start")[0].pid;
  ::kill(p.pid, SIGINT);
  const int st = wait_proc(p, 10);
  ASSERT_TRUE(WIFEXITED(st)) << st;
  EXPECT_EQ(WEXITSTATUS(st), 3);
  EXPECT_NE(slurp(p.err).find("stubborn did not stop cleanly: signal 9 (SIGKILL)"), std::string::npos)
      << slurp(p.err);
  EXPECT_FALSE(pid_alive(pid));
}

TEST(LaunchCli, AKilledSupervisorLeaksNoChild) {
  const std::string dir = temp_dir("orphan");
  const std::string rec = dir + "/record.txt";
  const std::string file = dir + "/two.yaml";
  write_text(file, "processes:\n" + proc_yaml("one", rec, "") + proc_yaml("two", rec, ""));
  Proc p = spawn({kBin + "/pitsense-launch", file}, dir);
  ASSERT_TRUE(eventually([&] { return records_of(rec, "start").size() == 2; }, 5)) << slurp(p.err);
  ::kill(p.pid, SIGKILL);
  wait_proc(p, 5);
  for (const auto& r : records_of(rec, "start")) {
    EXPECT_TRUE(eventually([&] { return !pid_alive(r.pid); }, 3)) << r.name << " " << r.pid;
  }
  EXPECT_EQ(records_of(rec, "term").size(), 2u) << "PR_SET_PDEATHSIG delivered SIGTERM";
}

TEST(LaunchCli, AnInvalidLaunchFileExitsTwoNamingFileKeyAndReason) {
  const std::string dir = temp_dir("bad");
  const std::string file = dir + "/bad.yaml";
  write_text(file, "processes:\n  - name: a\n    command: " LAUNCH_TEST_CHILD "\n    restarts: 3\n");
  EXPECT_EQ(run({kBin + "/pitsense-launch", file}, dir), 2);
  EXPECT_NE(slurp(dir + "/stderr.txt").find(file + ":processes[0].restarts: unknown key"), std::string::npos)
      << slurp(dir + "/stderr.txt");
}

TEST(LaunchCli, AMissingCommandOrConfigFileIsReportedBeforeAnythingStarts) {
  const std::string dir = temp_dir("pre");
  const std::string file = dir + "/pre.yaml";
  write_text(file, "processes:\n  - name: a\n    command: pitsense-no-such-service\n"
                   "  - name: b\n    command: " LAUNCH_TEST_CHILD "\n    config: no/such/config.yaml\n");
  EXPECT_EQ(run({kBin + "/pitsense-launch", "--check", file}, dir), 2);
  const std::string err = slurp(dir + "/stderr.txt");
  EXPECT_NE(err.find(file + ":processes[0].command: 'pitsense-no-such-service' not found"), std::string::npos) << err;
  EXPECT_NE(err.find(file + ":processes[1].config: no/such/config.yaml: no such file"), std::string::npos) << err;
}

TEST(LaunchCli, AllProcessesExitingCleanlyEndsTheLaunchWithZero) {
  const std::string dir = temp_dir("done");
  const std::string file = dir + "/done.yaml";
  write_text(file, "processes:\n  - name: quick\n    command: " LAUNCH_TEST_CHILD
                   "\n    args: [--print, 1, --exit, 0]\n");
  EXPECT_EQ(run({kBin + "/pitsense-launch", file}, dir), 0) << slurp(dir + "/stderr.txt");
  EXPECT_NE(slurp(dir + "/stdout.txt").find("[quick] line 0"), std::string::npos);
}

TEST(LaunchCli, TheShippedLaunchFilesPassTheirPreflightCheckFromTheRepositoryRoot) {
  for (const char* svc : {"pitsense-sim", "pitsense-timesync", "pitsense-pose", "pitsense-assembler",
                          "pitsense-conditioner"}) {
    if (::access((kBin + "/" + svc).c_str(), X_OK) != 0) GTEST_SKIP() << svc << " is not built";
  }
  for (const char* f : {"deploy/launch/pipeline.yaml", "deploy/launch/sim-pipeline.yaml"}) {
    const std::string dir = temp_dir("shipped");
    EXPECT_EQ(run({kBin + "/pitsense-launch", "--check", f}, dir, 10, PITSENSE_SOURCE_DIR), 0)
        << f << ": " << slurp(dir + "/stderr.txt");
  }
}

TEST(Dispatcher, ListsTheSubcommandsFoundBesideItWithDescriptions) {
  const std::string dir = temp_dir("help");
  EXPECT_EQ(run({kPitsense, "--help"}, dir), 0);
  const std::string out = slurp(dir + "/stdout.txt");
  EXPECT_NE(out.find("launch    start and supervise services from a launch file"), std::string::npos) << out;
  EXPECT_EQ(run({kPitsense}, dir), 0);
  EXPECT_NE(slurp(dir + "/stdout.txt").find("launch"), std::string::npos);
}

TEST(Dispatcher, AnUnknownSubcommandExitsTwoNamingItAndTheKnownOnes) {
  const std::string dir = temp_dir("unknown");
  EXPECT_EQ(run({kPitsense, "frobnicate", "--x"}, dir), 2);
  const std::string err = slurp(dir + "/stderr.txt");
  EXPECT_NE(err.find("unknown command 'frobnicate'"), std::string::npos) << err;
  for (const char* k : {"demo", "launch", "eval", "decode", "sim", "report"}) {
    EXPECT_NE(err.find(k), std::string::npos) << k << " in " << err;
  }
}

TEST(Dispatcher, PassesArgumentsThroughToTheSubcommand) {
  const std::string dir = temp_dir("args");
  EXPECT_EQ(run({kPitsense, "launch", "--help"}, dir), 0);
  EXPECT_NE(slurp(dir + "/stdout.txt").find("usage: pitsense launch"), std::string::npos);
  EXPECT_EQ(run({kPitsense, "launch", "--no-such-flag"}, dir), 2);
}
