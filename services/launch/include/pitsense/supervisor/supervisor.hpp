// OVERVIEW
// Supervisor: starts processes (ProcessSpec, common/launch), forwards their output line by
// line prefixed "[name] ", restarts them per their RestartRules with backoff, and stops them
// in reverse start order (SIGTERM, then SIGKILL after stop_timeout_s). Used by
// `pitsense launch` and, as a library, by `pitsense demo`.
//
//   pitsense::launch::SupervisorOptions opts;
//   opts.log_dir = "out/logs";
//   pitsense::launch::Supervisor sup(opts);
//   ProcessSpec p;
//   p.name = "sim";
//   p.command = "pitsense-sim";
//   p.args = {"--time", "real"};
//   if (auto s = sup.start(p); !s) die(s.error());
//   auto st = sup.wait_for_exit("sim", Duration::from_seconds(30));   // nullopt on timeout
//   sup.stop_all();
//
// Processes: each child runs in its own process group (stop and kill reach its children
// too), with stdin from /dev/null, stdout+stderr into one pipe, default signal dispositions
// and an empty signal mask, and PR_SET_PDEATHSIG=SIGTERM so that a supervisor that dies
// (even by SIGKILL) does not leak it. After a child exits, its group is SIGKILLed so that
// nothing it spawned outlives it.
//
// Threading: one internal thread forks, reaps (waitpid on its own pids only, never -1),
// reads the pipes and runs the timers; it lives as long as the Supervisor. All public
// methods are thread-safe. Signals are not touched: a program that wants SIGINT/SIGTERM to
// stop the supervisor blocks or handles them itself (see services/launch/main.cpp). Writing
// to a closed out_fd raises SIGPIPE unless the program ignores it.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "pitsense/core/result.hpp"
#include "pitsense/core/time.hpp"
#include "pitsense/launch/launch_file.hpp"
#include "pitsense/launch/restart.hpp"

namespace pitsense::launch {

enum class ProcessState {
  running,   // a child is alive
  backoff,   // exited, waiting to be restarted
  stopping,  // SIGTERM (or SIGKILL) sent on request, waiting for it to exit
  done,      // exited cleanly and not restarted
  failed,    // gave up: restarts exhausted, restart: never with a failure, or exec failed
  stopped,   // stopped on request (or exited while a stop of everything was under way)
};
const char* to_string(ProcessState s);
/// done, failed and stopped are terminal: nothing more happens until start() again.
bool is_terminal(ProcessState s);

struct ProcessStatus {
  std::string name;
  ProcessState state = ProcessState::running;
  int pid = -1;              // of the live child, -1 when none
  int restarts = 0;          // total restarts since start()
  int streak = 0;            // restarts in the current streak (what max_restarts counts)
  std::optional<ExitStatus> last_exit;
  bool killed = false;       // needed SIGKILL after stop_timeout_s when stopped
  /// Stopped on request and ended by exit 0, exit 143 or SIGTERM without needing SIGKILL.
  bool stopped_cleanly = false;
};

struct SupervisorOptions {
  /// Bare command names resolve here first, then on PATH; "" = the directory of this
  /// executable (/proc/self/exe), i.e. build/bin beside `pitsense`.
  std::string bin_dir;
  /// Prefixed lines ("[name] text\n") are written here; -1 = nowhere.
  int out_fd = 1;
  /// If not empty, each child's lines (unprefixed) are appended to <log_dir>/<name>.log;
  /// the directory is created.
  std::string log_dir;
  /// Prefix of the supervisor's own messages ("[launch] started sim (pid 123)").
  std::string self_name = "launch";
  /// Called with (name, line) for every line, including the supervisor's own messages
  /// (name = self_name), on the internal thread with the internal lock held: it must not
  /// call back into the Supervisor. Lines are emitted before the state change they precede
  /// becomes visible (wait_for_exit() returns after the exit message was written).
  std::function<void(const std::string& name, const std::string& line)> on_line;
};

/// Resolves a command as the supervisor will: absolute or containing '/' -> as given
/// (relative to the working directory); a bare name -> <bin_dir>/<name> if executable,
/// else the first executable on PATH. Error code "not_found".
Result<std::string> resolve_command(const std::string& command, const std::string& bin_dir);
/// Directory holding the running executable (from /proc/self/exe).
std::string self_exe_dir();

class Supervisor {
 public:
  explicit Supervisor(SupervisorOptions opts = {});
  /// Stops everything (stop_all()) and joins the internal thread.
  ~Supervisor();
  Supervisor(const Supervisor&) = delete;
  Supervisor& operator=(const Supervisor&) = delete;

  /// Starts `spec` now (spec.env is added to this process's environment). Errors: name
  /// already live ("already_running"), invalid name, command not found, exec failed
  /// ("exec_failed"; the process is then in state failed). A terminal process of the same
  /// name is replaced, keeping its place in the stop order.
  Status start(const ProcessSpec& spec);
  /// Stops one process (SIGTERM, SIGKILL after its stop_timeout_s) and waits for it;
  /// a process waiting in backoff is just not restarted. Error "unknown" for a bad name.
  Status stop(const std::string& name);
  /// Stops every live process in reverse start order, one after the other, and returns when
  /// all are terminal. No restarts happen while it runs.
  void stop_all();

  /// Waits until `name` is terminal; returns its last exit, nullopt on timeout or if it
  /// never ran.
  std::optional<ExitStatus> wait_for_exit(const std::string& name, Duration timeout);
  /// Waits until any process changes state (or restarts); false on timeout.
  bool wait_for_change(Duration timeout);

  std::optional<ProcessStatus> status(const std::string& name) const;
  /// Every process in start order.
  std::vector<ProcessStatus> statuses() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pitsense::launch
