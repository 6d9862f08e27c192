// The supervisor library against real child processes (launch_test_child).
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <mutex>

#include "pitsense/supervisor/supervisor.hpp"
#include "test_util.hpp"

using namespace pitsense;
using namespace pitsense::launch;
using namespace launch_test;

namespace {

ProcessSpec child(const std::string& name, std::vector<std::string> args) {
  ProcessSpec p;
  p.name = name;
  p.command = LAUNCH_TEST_CHILD;
  p.args = std::move(args);
  p.restart.policy = RestartPolicy::never;
  p.stop_timeout_s = 2.0;
  return p;
}

struct Fixture : ::testing::Test {
  std::string dir = temp_dir("sup");
  std::string rec = dir + "/record.txt";
  std::string out_path = dir + "/out.txt";
  int out_fd = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_APPEND, 0644);
  ~Fixture() override { ::close(out_fd); }
  SupervisorOptions opts() {
    SupervisorOptions o;
    o.out_fd = out_fd;
    return o;
  }
};

using SupervisorTest = Fixture;

}  // namespace

TEST_F(SupervisorTest, PrefixesEveryLineOfStdoutAndStderrWithTheProcessName) {
  auto o = opts();
  o.log_dir = dir + "/logs";
  std::vector<std::string> seen;
  std::mutex mu;
  o.on_line = [&](const std::string& name, const std::string& line) {
    std::lock_guard lk(mu);
    if (name == "talker") seen.push_back(line);
  };
  {
    Supervisor sup(o);
    auto p = child("talker", {"--print", "3", "--exit", "0"});
    p.env["TEST_CHILD_ECHO"] = "hello-env";
    ASSERT_TRUE(sup.start(p).ok());
    auto e = sup.wait_for_exit("talker", Duration::from_seconds(5));
    ASSERT_TRUE(e.has_value());
    EXPECT_TRUE(e->clean());
    EXPECT_EQ(sup.status("talker")->state, ProcessState::done);
  }
  const std::string out = slurp(out_path);
  for (const char* l : {"[talker] line 0\n", "[talker] line 1\n", "[talker] line 2\n",
                        "[talker] stderr line\n", "[talker] env hello-env\n", "[launch] started talker"}) {
    EXPECT_NE(out.find(l), std::string::npos) << "missing '" << l << "' in:\n" << out;
  }
  const std::string log = slurp(dir + "/logs/talker.log");
  EXPECT_NE(log.find("line 0\nline 1\nline 2\n"), std::string::npos) << log;
  EXPECT_EQ(log.find("[talker]"), std::string::npos) << "log file lines are unprefixed";
  std::lock_guard lk(mu);
  EXPECT_EQ(std::count(seen.begin(), seen.end(), "line 1"), 1);
}

TEST_F(SupervisorTest, RestartsACrashingProcessWithBackoffThenGivesUp) {
  // The supervisor's own messages, timestamped as they are emitted: the wait between an exit
  // and the next start is the backoff delay, whatever the child's start-up time.
  std::mutex mu;
  std::vector<std::pair<std::string, std::chrono::steady_clock::time_point>> events;
  auto o = opts();
  o.on_line = [&](const std::string& name, const std::string& line) {
    if (name != "launch") return;
    std::lock_guard lk(mu);
    events.emplace_back(line.substr(0, line.find(':')), std::chrono::steady_clock::now());
  };
  Supervisor sup(o);
  auto p = child("crasher", {"--name", "crasher", "--record", rec, "--crash", "segv"});
  p.restart.policy = RestartPolicy::on_failure;
  p.restart.backoff = {.initial_s = 0.1, .max_s = 0.2, .factor = 2.0};
  p.restart.max_restarts = 3;
  ASSERT_TRUE(sup.start(p).ok());
  auto e = sup.wait_for_exit("crasher", Duration::from_seconds(10));
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->kind, ExitStatus::Kind::signaled);
  EXPECT_EQ(e->signal, SIGSEGV);
  auto st = sup.status("crasher");
  EXPECT_EQ(st->state, ProcessState::failed);
  EXPECT_EQ(st->restarts, 3);
  EXPECT_EQ(records_of(rec, "start").size(), 4u) << "first run + 3 restarts";

  std::lock_guard lk(mu);
  std::vector<double> gaps_s;  // "crasher exited" -> following "started crasher ..."
  for (size_t i = 0; i + 1 < events.size(); ++i) {
    if (events[i].first == "crasher exited" && events[i + 1].first.rfind("started crasher", 0) == 0) {
      gaps_s.push_back(std::chrono::duration<double>(events[i + 1].second - events[i].second).count());
    }
  }
  ASSERT_EQ(gaps_s.size(), 3u);
  const double expected_s[] = {0.1, 0.2, 0.2};  // initial, doubled, capped at max
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_GE(gaps_s[i], expected_s[i] - 0.005) << "restart " << i + 1;
    // Generous: CI machines are loaded; the lower bound and the logged delays are the check.
    EXPECT_LT(gaps_s[i], expected_s[i] + 0.5) << "restart " << i + 1;
  }
  const std::string out = slurp(out_path);
  EXPECT_NE(out.find("[launch] crasher exited: signal 11 (SIGSEGV); restart 1/3 in 0.10 s"), std::string::npos) << out;
  EXPECT_NE(out.find("[launch] crasher exited: signal 11 (SIGSEGV); restart 2/3 in 0.20 s"), std::string::npos) << out;
  EXPECT_NE(out.find("[launch] crasher exited: signal 11 (SIGSEGV); restart 3/3 in 0.20 s"), std::string::npos) << out;
  EXPECT_NE(out.find("[launch] crasher failed permanently: signal 11 (SIGSEGV) after 3 restarts"), std::string::npos) << out;
}

TEST_F(SupervisorTest, ReportsAbortAndExitCodesOfProcessesThatAreNotRestarted) {
  Supervisor sup(opts());
  ASSERT_TRUE(sup.start(child("aborter", {"--crash", "abort", "--after-ms", "20"})).ok());
  ASSERT_TRUE(sup.start(child("three", {"--exit", "3"})).ok());
  ASSERT_TRUE(sup.start(child("zero", {"--exit", "0"})).ok());
  auto a = sup.wait_for_exit("aborter", Duration::from_seconds(5));
  auto t = sup.wait_for_exit("three", Duration::from_seconds(5));
  auto z = sup.wait_for_exit("zero", Duration::from_seconds(5));
  ASSERT_TRUE(a && t && z);
  EXPECT_EQ(a->describe(), "signal 6 (SIGABRT)");
  EXPECT_EQ(t->describe(), "exit code 3");
  EXPECT_EQ(sup.status("aborter")->state, ProcessState::failed);
  EXPECT_EQ(sup.status("three")->state, ProcessState::failed);
  EXPECT_EQ(sup.status("zero")->state, ProcessState::done);
  EXPECT_EQ(sup.status("three")->restarts, 0);
}

TEST_F(SupervisorTest, StopAllStopsInReverseStartOrderAndLeavesNoProcess) {
  Supervisor sup(opts());
  for (const char* n : {"first", "second", "third"}) {
    ASSERT_TRUE(sup.start(child(n, {"--name", n, "--record", rec})).ok());
  }
  ASSERT_TRUE(eventually([&] { return records_of(rec, "start").size() == 3; }, 5));
  std::vector<int> pids;
  for (const auto& s : sup.statuses()) pids.push_back(s.pid);
  for (int pid : pids) EXPECT_TRUE(pid_alive(pid));
  sup.stop_all();
  const auto terms = records_of(rec, "term");
  ASSERT_EQ(terms.size(), 3u);
  EXPECT_EQ(terms[0].name, "third");
  EXPECT_EQ(terms[1].name, "second");
  EXPECT_EQ(terms[2].name, "first");
  for (const auto& s : sup.statuses()) {
    EXPECT_EQ(s.state, ProcessState::stopped) << s.name;
    EXPECT_TRUE(s.stopped_cleanly) << s.name;
    EXPECT_FALSE(s.killed) << s.name;
  }
  for (int pid : pids) EXPECT_FALSE(pid_alive(pid)) << pid;
}

TEST_F(SupervisorTest, SigkillsAChildThatIgnoresSigtermAfterItsStopTimeout) {
  Supervisor sup(opts());
  auto p = child("stubborn", {"--name", "stubborn", "--record", rec, "--ignore-term"});
  p.stop_timeout_s = 0.3;
  ASSERT_TRUE(sup.start(p).ok());
  ASSERT_TRUE(eventually([&] { return records_of(rec, "start").size() == 1; }, 5));
  const int pid = sup.status("stubborn")->pid;
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(sup.stop("stubborn").ok());
  const double took_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(took_s, 0.3);
  EXPECT_LT(took_s, 2.0);
  EXPECT_EQ(records_of(rec, "term").size(), 1u) << "it did get SIGTERM first";
  auto st = sup.status("stubborn");
  EXPECT_TRUE(st->killed);
  EXPECT_FALSE(st->stopped_cleanly);
  ASSERT_TRUE(st->last_exit.has_value());
  EXPECT_EQ(st->last_exit->signal, SIGKILL);
  EXPECT_FALSE(pid_alive(pid));
}

TEST_F(SupervisorTest, KillsWhatAStoppedChildLeftInItsProcessGroup) {
  Supervisor sup(opts());
  ASSERT_TRUE(sup.start(child("parent", {"--name", "parent", "--record", rec, "--grandchild"})).ok());
  ASSERT_TRUE(eventually([&] { return records_of(rec, "grandchild").size() == 1; }, 5));
  const int grandchild = records_of(rec, "grandchild")[0].pid;
  EXPECT_TRUE(pid_alive(grandchild));
  sup.stop_all();
  EXPECT_TRUE(eventually([&] { return !pid_alive(grandchild); }, 2)) << grandchild;
}

TEST_F(SupervisorTest, DoesNotRestartAProcessWhileItIsBeingStopped) {
  Supervisor sup(opts());
  auto p = child("steady", {"--name", "steady", "--record", rec});
  p.restart.policy = RestartPolicy::always;
  ASSERT_TRUE(sup.start(p).ok());
  ASSERT_TRUE(eventually([&] { return records_of(rec, "start").size() == 1; }, 5));
  sup.stop_all();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(records_of(rec, "start").size(), 1u);
  EXPECT_EQ(sup.status("steady")->state, ProcessState::stopped);
}

TEST_F(SupervisorTest, AFileThatCannotBeExecutedFailsTheStartWithoutRestarts) {
  const std::string bogus = dir + "/not-a-program";
  write_text(bogus, "\x01\x02 this is not an executable format\n");
  ::chmod(bogus.c_str(), 0755);
  Supervisor sup(opts());
  ProcessSpec p = child("bogus", {});
  p.command = bogus;
  p.restart.policy = RestartPolicy::always;
  Status s = sup.start(p);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, "exec_failed");
  EXPECT_EQ(sup.status("bogus")->state, ProcessState::failed);
  EXPECT_EQ(sup.status("bogus")->restarts, 0);

  ProcessSpec missing = child("missing", {});
  missing.command = "pitsense-no-such-program";
  Status m = sup.start(missing);
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error().code, "not_found");
}

TEST_F(SupervisorTest, RefusesASecondProcessWithALiveName) {
  Supervisor sup(opts());
  ASSERT_TRUE(sup.start(child("one", {})).ok());
  Status s = sup.start(child("one", {}));
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, "already_running");
}

TEST(ResolveCommand, FindsBareNamesInTheBinDirThenOnPath) {
  auto beside = resolve_command("pitsense-launch", PITSENSE_BIN_DIR);
  ASSERT_TRUE(beside.ok());
  EXPECT_EQ(beside.value(), std::string(PITSENSE_BIN_DIR) + "/pitsense-launch");
  auto on_path = resolve_command("sh", PITSENSE_BIN_DIR);
  ASSERT_TRUE(on_path.ok());
  EXPECT_EQ(on_path.value().substr(on_path.value().size() - 3), "/sh");
  EXPECT_FALSE(resolve_command("./does/not/exist", PITSENSE_BIN_DIR).ok());
}
