// pitsense-launch (`pitsense launch FILE.yaml`): starts the processes of a launch file in
// order, supervises them (prefixed logs, restart with backoff) and stops them in reverse
// order on SIGINT/SIGTERM/SIGHUP. Exit codes: services/launch/README.md.
#include <signal.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "pitsense/bus/topics.hpp"
#include "pitsense/launch/launch_file.hpp"
#include "pitsense/supervisor/supervisor.hpp"

using namespace pitsense;
using namespace pitsense::launch;

namespace {

constexpr int kExitOk = 0;
constexpr int kExitFailed = 1;
constexpr int kExitUsage = 2;
constexpr int kExitUncleanStop = 3;

void usage(std::ostream& os) {
  os << "usage: pitsense launch [--log-dir DIR] [--bin-dir DIR] [--check] FILE.yaml\n"
        "Starts the processes of a launch file (deploy/launch/*.yaml) in order, prefixes their\n"
        "output with [name], restarts them per their restart policy and stops them in reverse\n"
        "order on SIGINT/SIGTERM. Relative paths in the file are relative to the working\n"
        "directory.\n"
        "  --log-dir DIR  also append each process's output to DIR/<name>.log\n"
        "  --bin-dir DIR  look bare command names up here first (default: beside this program)\n"
        "  --check        validate the file, the commands and the --config files, then exit\n"
        "exit: 0 stopped on request (or all exited cleanly), 1 a process failed permanently,\n"
        "      2 usage or invalid launch file, 3 stopped on request but not cleanly\n";
}

void say(const std::string& line) {
  const std::string s = "[launch] " + line + "\n";
  [[maybe_unused]] ssize_t n = ::write(1, s.data(), s.size());
}

// Commands resolve and every file given after --config exists; errors as file:key: reason.
std::vector<std::string> preflight(const LaunchFile& lf, const std::string& bin_dir) {
  std::vector<std::string> errs;
  std::error_code ec;
  const std::string cwd = std::filesystem::current_path(ec).string();
  for (size_t i = 0; i < lf.processes.size(); ++i) {
    const ProcessSpec& p = lf.processes[i];
    const std::string key = lf.file + ":processes[" + std::to_string(i) + "]";
    if (auto r = resolve_command(p.command, bin_dir); !r) errs.push_back(key + ".command: " + r.error().message);
    for (size_t a = 0; a + 1 < p.args.size(); ++a) {
      if (p.args[a] != "--config") continue;
      const std::string& f = p.args[a + 1];
      if (!std::filesystem::is_regular_file(f, ec)) {
        errs.push_back(key + ".config: " + f + ": no such file (relative to the working directory " +
                       cwd + ")");
      }
    }
  }
  return errs;
}

// Waits up to `seconds` for one of `sigs`; returns the signal, 0 on timeout.
int wait_signal(const sigset_t& sigs, double seconds) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(seconds);
  ts.tv_nsec = static_cast<long>((seconds - static_cast<double>(ts.tv_sec)) * 1e9);
  for (;;) {
    const int s = ::sigtimedwait(&sigs, nullptr, &ts);
    if (s > 0) return s;
    if (errno == EINTR) continue;
    return 0;
  }
}

std::string describe_failure(const ProcessStatus& s) {
  return s.name + " failed permanently: " + (s.last_exit ? s.last_exit->describe() : "not started") +
         " after " + std::to_string(s.restarts) + " restart" + (s.restarts == 1 ? "" : "s");
}

// Stops everything and turns the outcome into the exit code.
int shut_down(Supervisor& sup, bool requested) {
  sup.stop_all();
  int code = kExitOk;
  for (const auto& s : sup.statuses()) {
    if (s.state == ProcessState::failed) {
      std::cerr << "pitsense launch: " << describe_failure(s) << "\n";
      code = kExitFailed;
    }
  }
  if (code != kExitOk) return code;
  for (const auto& s : sup.statuses()) {
    if (requested && s.state == ProcessState::stopped && !s.stopped_cleanly) {
      std::cerr << "pitsense launch: " << s.name << " did not stop cleanly: "
                << (s.last_exit ? s.last_exit->describe() : "unknown")
                << (s.killed ? " (SIGKILLed after stop_timeout_s)" : "") << "\n";
      code = kExitUncleanStop;
    }
  }
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  std::string file, log_dir, bin_dir;
  bool check_only = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      usage(std::cout);
      return kExitOk;
    } else if (a == "--check") {
      check_only = true;
    } else if ((a == "--log-dir" || a == "--bin-dir") && i + 1 < argc) {
      (a == "--log-dir" ? log_dir : bin_dir) = argv[++i];
    } else if (!a.empty() && a[0] != '-' && file.empty()) {
      file = a;
    } else {
      std::cerr << "pitsense launch: unexpected argument '" << a << "'\n";
      usage(std::cerr);
      return kExitUsage;
    }
  }
  if (file.empty()) {
    usage(std::cerr);
    return kExitUsage;
  }
  if (bin_dir.empty()) bin_dir = self_exe_dir();

  auto lf = load_launch_file(file);
  if (!lf) {
    std::cerr << lf.error().message << "\n";
    return kExitUsage;
  }
  if (auto errs = preflight(*lf, bin_dir); !errs.empty()) {
    for (const auto& e : errs) std::cerr << e << "\n";
    return kExitUsage;
  }
  // The machine namespace of this host (bus/topics.hpp): PITSENSE_MACHINE in `env`, checked
  // here so that a bad name stops the launch before any process starts.
  {
    bool bad = false;
    auto check = [&](const std::map<std::string, std::string>& env, const std::string& key) {
      auto it = env.find("PITSENSE_MACHINE");
      if (it == env.end()) return;
      if (auto st = pitsense::bus::validate_machine(it->second); !st.ok()) {
        std::cerr << file << ":" << key << ".PITSENSE_MACHINE: " << st.error().message << "\n";
        bad = true;
      }
    };
    check(lf->env, "env");
    for (size_t i = 0; i < lf->processes.size(); ++i)
      check(lf->processes[i].env, "processes[" + std::to_string(i) + "].env");
    if (bad) return kExitUsage;
  }
  if (check_only) {
    std::cout << file << ": ok (" << lf->processes.size() << " processes)\n";
    return kExitOk;
  }

  // Signals are taken synchronously (sigtimedwait) by this thread; blocked before the
  // supervisor thread exists so that it inherits the mask. Children get an empty mask.
  sigset_t sigs;
  sigemptyset(&sigs);
  sigaddset(&sigs, SIGINT);
  sigaddset(&sigs, SIGTERM);
  sigaddset(&sigs, SIGHUP);
  ::sigprocmask(SIG_BLOCK, &sigs, nullptr);
  ::signal(SIGPIPE, SIG_IGN);

  SupervisorOptions opts;
  opts.bin_dir = bin_dir;
  opts.log_dir = log_dir;
  Supervisor sup(opts);

  auto any_failed = [&] {
    for (const auto& s : sup.statuses()) {
      if (s.state == ProcessState::failed) return true;
    }
    return false;
  };
  auto on_signal = [&](int sig) {
    say(std::string("received ") + signal_name(sig) + ": stopping in reverse order");
    return shut_down(sup, true);
  };

  for (const ProcessSpec& p0 : lf->processes) {
    ProcessSpec p = p0;
    p.env = merged_env(*lf, p0);
    if (auto s = sup.start(p); !s) {
      std::cerr << "pitsense launch: cannot start " << p.name << ": " << s.error().message << "\n";
      shut_down(sup, false);
      return kExitFailed;
    }
    // ready_delay_s, in slices so that a signal or a failure is acted on promptly.
    const auto until = SteadyTime::now() + Duration::from_seconds(p.ready_delay_s);
    for (int guard = 0; guard < 1'000'000; ++guard) {
      const double left = (until - SteadyTime::now()).seconds();
      if (left <= 0) break;
      if (int sig = wait_signal(sigs, std::min(left, 0.05)); sig) return on_signal(sig);
      if (any_failed()) return shut_down(sup, false);
    }
  }

  for (;;) {
    if (int sig = wait_signal(sigs, 0.1); sig) return on_signal(sig);
    if (any_failed()) return shut_down(sup, false);
    bool all_done = true;
    for (const auto& s : sup.statuses()) all_done = all_done && is_terminal(s.state);
    if (all_done) {
      say("all processes exited");
      return shut_down(sup, false);
    }
  }
}
