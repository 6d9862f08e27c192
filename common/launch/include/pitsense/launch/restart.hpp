// Restart policy of a supervised process, as pure functions of its exit and history.
// The supervisor (services/launch) feeds exits in and sleeps the returned delays; nothing
// here reads a clock or touches a process.
#pragma once

#include <string>

namespace pitsense::launch {

enum class RestartPolicy { never, on_failure, always };

/// Parses "never" | "on-failure" | "always".
bool parse_restart_policy(const std::string& text, RestartPolicy* out);
const char* to_string(RestartPolicy p);

/// Exponential backoff: the k-th consecutive restart (k = 0, 1, ...) waits
/// min(initial_s * factor^k, max_s) seconds.
struct Backoff {
  double initial_s = 0.5;  // [s] delay before the first restart
  double max_s = 10.0;     // [s] cap
  double factor = 2.0;     // [-] growth per consecutive restart, >= 1
};

/// Delay before restart number `k` (0-based count of restarts already done in this streak) [s].
[[nodiscard]] double backoff_delay_s(const Backoff& b, int k);

/// How a process ended, decoded from a wait status (or a failed exec).
struct ExitStatus {
  enum class Kind { exited, signaled, exec_failed };
  Kind kind = Kind::exited;
  int code = 0;    // exit code (Kind::exited), errno (Kind::exec_failed)
  int signal = 0;  // signal number (Kind::signaled)

  [[nodiscard]] bool clean() const { return kind == Kind::exited && code == 0; }
  /// "exit code 3", "signal 11 (SIGSEGV)", "exec failed: No such file or directory".
  [[nodiscard]] std::string describe() const;
};

/// Name of a signal, "SIGSEGV"; "SIG<n>" for unknown numbers.
std::string signal_name(int sig);

struct RestartRules {
  RestartPolicy policy = RestartPolicy::on_failure;
  Backoff backoff;
  int max_restarts = 5;          // restarts allowed in one streak; -1 = unlimited
  double stable_after_s = 60.0;  // [s] a run at least this long resets the streak
};

struct RestartDecision {
  enum class Action { restart, done, failed };
  Action action = Action::done;
  double delay_s = 0.0;  // [s] wait before restarting (Action::restart)
  int streak = 0;        // restarts in the current streak after this decision
};

/// What to do after an unrequested exit. `streak` is the number of restarts already done in
/// the current streak, `run_s` how long the process that just ended ran [s].
///   never:      clean exit -> done, else failed.
///   on-failure: clean exit -> done; else restart while the streak allows, else failed.
///   always:     restart while the streak allows; then done if clean, else failed.
/// A failed exec is never restarted (it would fail the same way).
[[nodiscard]] RestartDecision decide_restart(const RestartRules& rules, const ExitStatus& exit,
                                             int streak, double run_s);

}  // namespace pitsense::launch
