#include "pitsense/launch/restart.hpp"

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstring>

namespace pitsense::launch {

bool parse_restart_policy(const std::string& text, RestartPolicy* out) {
  if (text == "never") *out = RestartPolicy::never;
  else if (text == "on-failure") *out = RestartPolicy::on_failure;
  else if (text == "always") *out = RestartPolicy::always;
  else return false;
  return true;
}

const char* to_string(RestartPolicy p) {
  switch (p) {
    case RestartPolicy::never: return "never";
    case RestartPolicy::on_failure: return "on-failure";
    case RestartPolicy::always: return "always";
  }
  return "?";
}

double backoff_delay_s(const Backoff& b, int k) {
  if (k < 0) k = 0;
  const double factor = std::max(1.0, b.factor);
  // Grow step by step so a long streak never overflows to inf.
  double d = b.initial_s;
  for (int i = 0; i < k && d < b.max_s; ++i) d *= factor;
  return std::clamp(d, 0.0, std::max(0.0, b.max_s));
}

std::string signal_name(int sig) {
  switch (sig) {
    case SIGHUP: return "SIGHUP";
    case SIGINT: return "SIGINT";
    case SIGQUIT: return "SIGQUIT";
    case SIGILL: return "SIGILL";
    case SIGTRAP: return "SIGTRAP";
    case SIGABRT: return "SIGABRT";
    case SIGBUS: return "SIGBUS";
    case SIGFPE: return "SIGFPE";
    case SIGKILL: return "SIGKILL";
    case SIGUSR1: return "SIGUSR1";
    case SIGSEGV: return "SIGSEGV";
    case SIGUSR2: return "SIGUSR2";
    case SIGPIPE: return "SIGPIPE";
    case SIGALRM: return "SIGALRM";
    case SIGTERM: return "SIGTERM";
    default: return "SIG" + std::to_string(sig);
  }
}

std::string ExitStatus::describe() const {
  switch (kind) {
    case Kind::exited: return "exit code " + std::to_string(code);
    case Kind::signaled: return "signal " + std::to_string(signal) + " (" + signal_name(signal) + ")";
    case Kind::exec_failed: return std::string("exec failed: ") + std::strerror(code);
  }
  return "?";
}

RestartDecision decide_restart(const RestartRules& rules, const ExitStatus& exit, int streak,
                               double run_s) {
  using A = RestartDecision::Action;
  if (run_s >= rules.stable_after_s) streak = 0;  // it ran long enough: a fresh streak
  const bool clean = exit.clean();
  const bool may_restart = rules.max_restarts < 0 || streak < rules.max_restarts;
  const A end = clean ? A::done : A::failed;
  if (exit.kind == ExitStatus::Kind::exec_failed) return {A::failed, 0.0, streak};
  switch (rules.policy) {
    case RestartPolicy::never: return {end, 0.0, streak};
    case RestartPolicy::on_failure:
      if (clean) return {A::done, 0.0, streak};
      [[fallthrough]];
    case RestartPolicy::always:
      if (!may_restart) return {end, 0.0, streak};
      return {A::restart, backoff_delay_s(rules.backoff, streak), streak + 1};
  }
  return {end, 0.0, streak};
}

}  // namespace pitsense::launch
