// Supervisor implementation: one internal thread owns every child (fork, waitpid, pipe reads,
// timers); public methods post requests to it and wait on a condition variable. Children are
// forked from that long-lived thread because PR_SET_PDEATHSIG fires when the *forking thread*
// exits, not only the process.
#include "pitsense/supervisor/supervisor.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <deque>
#include <filesystem>
#include <future>
#include <mutex>
#include <thread>

extern char** environ;

namespace pitsense::launch {

const char* to_string(ProcessState s) {
  switch (s) {
    case ProcessState::running: return "running";
    case ProcessState::backoff: return "backoff";
    case ProcessState::stopping: return "stopping";
    case ProcessState::done: return "done";
    case ProcessState::failed: return "failed";
    case ProcessState::stopped: return "stopped";
  }
  return "?";
}

bool is_terminal(ProcessState s) {
  return s == ProcessState::done || s == ProcessState::failed || s == ProcessState::stopped;
}

namespace {

constexpr int kTickMs = 20;                   // [ms] longest poll sleep (reap latency)
constexpr size_t kMaxLineBytes = 16 * 1024;   // longer partial lines are flushed as is
constexpr double kKillGraceS = 5.0;           // [s] wait after SIGKILL before giving up

bool executable(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(p.c_str(), X_OK) == 0;
}

std::string fmt_seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f s", s);
  return buf;
}

void write_all(int fd, const std::string& s) {
  size_t off = 0;
  while (off < s.size()) {
    const ssize_t n = ::write(fd, s.data() + off, s.size() - off);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;  // EPIPE, EBADF...: drop the output, never block the supervisor
    off += static_cast<size_t>(n);
  }
}

ExitStatus decode_wait_status(int st) {
  if (WIFEXITED(st)) return {ExitStatus::Kind::exited, WEXITSTATUS(st), 0};
  if (WIFSIGNALED(st)) return {ExitStatus::Kind::signaled, 0, WTERMSIG(st)};
  return {ExitStatus::Kind::exited, -1, 0};
}

bool clean_stop(const ExitStatus& e) {
  return e.clean() || (e.kind == ExitStatus::Kind::exited && e.code == 128 + SIGTERM) ||
         (e.kind == ExitStatus::Kind::signaled && e.signal == SIGTERM);
}

}  // namespace

Result<std::string> resolve_command(const std::string& command, const std::string& bin_dir) {
  if (command.empty()) return make_error("not_found", "empty command");
  if (command.find('/') != std::string::npos) {
    if (executable(command)) return command;
    return make_error("not_found", "'" + command + "' is not an executable file");
  }
  const std::string dir = bin_dir.empty() ? self_exe_dir() : bin_dir;
  if (!dir.empty() && executable(dir + "/" + command)) return dir + "/" + command;
  const char* path = std::getenv("PATH");
  std::string p = path ? path : "";
  size_t start = 0;
  while (start <= p.size()) {
    size_t end = p.find(':', start);
    if (end == std::string::npos) end = p.size();
    const std::string d = p.substr(start, end - start);
    if (!d.empty() && executable(d + "/" + command)) return d + "/" + command;
    start = end + 1;
  }
  return make_error("not_found", "'" + command + "' not found in " + dir + " nor on PATH");
}

std::string self_exe_dir() {
  std::error_code ec;
  auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return "";
  return p.parent_path().string();
}

struct Supervisor::Impl {
  struct Child {
    ProcessSpec spec;
    std::string path;  // resolved executable
    ProcessState state = ProcessState::stopped;
    pid_t pid = -1;
    int out = -1;  // read end of the child's stdout+stderr pipe
    std::string partial;
    int log = -1;
    int restarts = 0;
    int streak = 0;
    std::optional<ExitStatus> last_exit;
    bool killed = false;
    bool stopped_cleanly = false;
    SteadyTime started;
    SteadyTime restart_at;
    SteadyTime stop_deadline;
  };
  struct StartRequest {
    ProcessSpec spec;
    std::string path;
    std::promise<Status> done;
  };
  struct Line {
    std::string name;
    std::string text;
    int log = -1;
  };

  SupervisorOptions opts;
  mutable std::mutex mu;
  std::condition_variable cv;
  uint64_t generation = 0;
  std::vector<std::unique_ptr<Child>> children;  // start order
  std::deque<std::unique_ptr<StartRequest>> start_queue;
  std::deque<std::string> stop_queue;  // processed front to back, one at a time
  int stop_all_depth = 0;              // > 0 while a stop_all() runs: no restarts
  bool quit = false;
  std::vector<Line> pending;  // filled and emitted under mu
  int wake[2] = {-1, -1};
  std::thread thread;

  explicit Impl(SupervisorOptions o) : opts(std::move(o)) {
    if (opts.bin_dir.empty()) opts.bin_dir = self_exe_dir();
    if (!opts.log_dir.empty()) {
      std::error_code ec;
      std::filesystem::create_directories(opts.log_dir, ec);
    }
    if (::pipe2(wake, O_CLOEXEC | O_NONBLOCK) != 0) wake[0] = wake[1] = -1;
    thread = std::thread([this] { loop(); });
  }

  ~Impl() {
    {
      std::lock_guard lk(mu);
      quit = true;
    }
    poke();
    thread.join();
    for (auto& c : children) {
      if (c->out >= 0) ::close(c->out);
      if (c->log >= 0) ::close(c->log);
    }
    if (wake[0] >= 0) ::close(wake[0]);
    if (wake[1] >= 0) ::close(wake[1]);
  }

  void poke() {
    if (wake[1] >= 0) {
      const char b = 1;
      [[maybe_unused]] ssize_t n = ::write(wake[1], &b, 1);
    }
  }

  void changed() {  // under mu
    ++generation;
    cv.notify_all();
  }

  Child* find(const std::string& name) const {
    for (const auto& c : children) {
      if (c->spec.name == name) return c.get();
    }
    return nullptr;
  }

  static ProcessStatus snapshot(const Child& c);

  void say(const std::string& text) { pending.push_back({opts.self_name, text, -1}); }

  // ---- process control (internal thread, under mu) ----

  Status spawn(Child& c) {
    std::vector<std::string> argv_s;
    argv_s.push_back(c.path);
    argv_s.insert(argv_s.end(), c.spec.args.begin(), c.spec.args.end());
    std::vector<std::string> env_s;
    for (char** e = environ; e && *e; ++e) {
      std::string kv = *e;
      const std::string key = kv.substr(0, kv.find('='));
      if (!c.spec.env.count(key)) env_s.push_back(std::move(kv));
    }
    for (const auto& [k, v] : c.spec.env) env_s.push_back(k + "=" + v);
    std::vector<char*> argv, envp;
    for (auto& s : argv_s) argv.push_back(s.data());
    argv.push_back(nullptr);
    for (auto& s : env_s) envp.push_back(s.data());
    envp.push_back(nullptr);

    if (!opts.log_dir.empty() && c.log < 0) {
      const std::string lp = opts.log_dir + "/" + c.spec.name + ".log";
      c.log = ::open(lp.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    }
    int out[2], err[2];
    if (::pipe2(out, O_CLOEXEC) != 0) return make_error("spawn", std::strerror(errno), c.spec.name);
    if (::pipe2(err, O_CLOEXEC) != 0) {
      ::close(out[0]);
      ::close(out[1]);
      return make_error("spawn", std::strerror(errno), c.spec.name);
    }
    const int devnull = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
    const pid_t parent = ::getpid();
    const pid_t pid = ::fork();
    if (pid == 0) {
      // Child: async-signal-safe calls only until execve.
      ::setpgid(0, 0);
      ::prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (::getppid() != parent) ::_exit(128 + SIGTERM);  // supervisor already gone
      if (devnull >= 0) ::dup2(devnull, 0);
      ::dup2(out[1], 1);
      ::dup2(out[1], 2);
      struct sigaction sa {};
      sa.sa_handler = SIG_DFL;
      for (int s = 1; s < NSIG; ++s) {
        if (s != SIGKILL && s != SIGSTOP) ::sigaction(s, &sa, nullptr);
      }
      sigset_t none;
      sigemptyset(&none);
      ::sigprocmask(SIG_SETMASK, &none, nullptr);
#ifdef SYS_close_range
      ::syscall(SYS_close_range, 3u, ~0u, 4u /* CLOSE_RANGE_CLOEXEC */);  // host program's fds
#endif
      ::execve(argv[0], argv.data(), envp.data());
      const int e = errno;
      [[maybe_unused]] ssize_t n = ::write(err[1], &e, sizeof e);
      ::_exit(127);
    }
    const int fork_errno = errno;
    ::close(out[1]);
    ::close(err[1]);
    if (devnull >= 0) ::close(devnull);
    if (pid < 0) {
      ::close(out[0]);
      ::close(err[0]);
      return make_error("spawn", std::string("fork: ") + std::strerror(fork_errno), c.spec.name);
    }
    ::setpgid(pid, pid);  // also here, so kill(-pid) works whoever runs first
    int child_errno = 0;
    ssize_t n;
    do {
      n = ::read(err[0], &child_errno, sizeof child_errno);  // EOF = exec succeeded
    } while (n < 0 && errno == EINTR);
    ::close(err[0]);
    if (n == static_cast<ssize_t>(sizeof child_errno)) {
      int st = 0;
      while (::waitpid(pid, &st, 0) < 0 && errno == EINTR) {
      }
      ::close(out[0]);
      c.pid = -1;
      c.state = ProcessState::failed;
      c.last_exit = ExitStatus{ExitStatus::Kind::exec_failed, child_errno, 0};
      say(c.spec.name + " failed: cannot execute " + c.path + ": " + std::strerror(child_errno));
      changed();
      return make_error("exec_failed", "cannot execute " + c.path + ": " + std::strerror(child_errno),
                        c.spec.name);
    }
    ::fcntl(out[0], F_SETFL, ::fcntl(out[0], F_GETFL) | O_NONBLOCK);
    if (c.out >= 0) ::close(c.out);
    c.out = out[0];
    c.partial.clear();
    c.pid = pid;
    c.state = ProcessState::running;
    c.killed = false;
    c.stopped_cleanly = false;
    c.started = SteadyTime::now();
    say("started " + c.spec.name + " (pid " + std::to_string(pid) + ")");
    changed();
    return Ok{};
  }

  void flush_partial(Child& c) {
    if (!c.partial.empty()) {
      pending.push_back({c.spec.name, std::move(c.partial), c.log});
      c.partial.clear();
    }
  }

  // Reads what the pipe holds now; closes it at EOF.
  void drain(Child& c) {
    if (c.out < 0) return;
    char buf[8192];
    for (int i = 0; i < 64; ++i) {  // bounded, to stay fair between children
      const ssize_t n = ::read(c.out, buf, sizeof buf);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) return;  // EAGAIN: nothing more now
      if (n == 0) {
        ::close(c.out);
        c.out = -1;
        flush_partial(c);
        return;
      }
      for (ssize_t k = 0; k < n; ++k) {
        const char ch = buf[k];
        if (ch == '\n') {
          if (!c.partial.empty() && c.partial.back() == '\r') c.partial.pop_back();
          pending.push_back({c.spec.name, std::move(c.partial), c.log});
          c.partial.clear();
        } else {
          c.partial.push_back(ch);
          if (c.partial.size() >= kMaxLineBytes) flush_partial(c);
        }
      }
    }
  }

  bool stop_in_progress(const Child& c) const {
    return c.state == ProcessState::stopping || stop_all_depth > 0 ||
           std::find(stop_queue.begin(), stop_queue.end(), c.spec.name) != stop_queue.end();
  }

  void on_exit(Child& c, const ExitStatus& es, SteadyTime now) {
    drain(c);
    if (c.out >= 0) {  // the pipe may be held open by something the child left: stop reading
      ::close(c.out);
      c.out = -1;
    }
    flush_partial(c);
    ::kill(-c.pid, SIGKILL);  // anything left in its process group (ESRCH when none)
    c.pid = -1;
    c.last_exit = es;
    const double run_s = (now - c.started).seconds();
    if (stop_in_progress(c)) {
      c.state = ProcessState::stopped;
      c.stopped_cleanly = !c.killed && clean_stop(es);
      say(c.spec.name + " stopped: " + es.describe() + (c.killed ? " (after SIGKILL)" : ""));
      changed();
      return;
    }
    const RestartDecision d = decide_restart(c.spec.restart, es, c.streak, run_s);
    c.streak = d.streak;
    switch (d.action) {
      case RestartDecision::Action::restart: {
        c.state = ProcessState::backoff;
        c.restart_at = now + Duration::from_seconds(d.delay_s);
        const std::string of = c.spec.restart.max_restarts < 0
                                   ? std::string()
                                   : "/" + std::to_string(c.spec.restart.max_restarts);
        say(c.spec.name + " exited: " + es.describe() + "; restart " + std::to_string(c.streak) + of +
            " in " + fmt_seconds(d.delay_s));
        break;
      }
      case RestartDecision::Action::done:
        c.state = ProcessState::done;
        say(c.spec.name + " exited: " + es.describe());
        break;
      case RestartDecision::Action::failed:
        c.state = ProcessState::failed;
        say(c.spec.name + " failed permanently: " + es.describe() + " after " +
            std::to_string(c.restarts) + " restart" + (c.restarts == 1 ? "" : "s"));
        break;
    }
    changed();
  }

  void reap(SteadyTime now) {
    for (auto& c : children) {
      if (c->pid <= 0) continue;
      int st = 0;
      const pid_t r = ::waitpid(c->pid, &st, WNOHANG);
      if (r == c->pid) {
        on_exit(*c, decode_wait_status(st), now);
      } else if (r < 0 && errno == ECHILD) {  // reaped by someone else (waitpid(-1) in the host)
        on_exit(*c, ExitStatus{ExitStatus::Kind::exited, -1, 0}, now);
      }
    }
  }

  void signal_group(Child& c, int sig) {
    if (c.pid <= 1) return;
    if (::kill(-c.pid, sig) != 0) ::kill(c.pid, sig);  // no group (setpgid failed): the child
  }

  void run_stop_queue(SteadyTime now) {
    for (int guard = 0; guard < 1000 && !stop_queue.empty(); ++guard) {
      Child* c = find(stop_queue.front());
      if (!c || is_terminal(c->state)) {
        stop_queue.pop_front();
        changed();
        continue;
      }
      if (c->state == ProcessState::backoff) {
        c->state = ProcessState::stopped;
        c->stopped_cleanly = true;
        say(c->spec.name + " stopped (was waiting to restart)");
        stop_queue.pop_front();
        changed();
        continue;
      }
      if (c->state == ProcessState::running) {
        say("stopping " + c->spec.name + " (SIGTERM, pid " + std::to_string(c->pid) + ")");
        signal_group(*c, SIGTERM);
        c->state = ProcessState::stopping;
        c->stop_deadline = now + Duration::from_seconds(c->spec.stop_timeout_s);
        changed();
        return;
      }
      // stopping
      if (now >= c->stop_deadline) {
        if (!c->killed) {
          say(c->spec.name + " did not stop within " + fmt_seconds(c->spec.stop_timeout_s) + ": SIGKILL");
          signal_group(*c, SIGKILL);
          c->killed = true;
          c->stop_deadline = now + Duration::from_seconds(kKillGraceS);
        } else {
          say(c->spec.name + " (pid " + std::to_string(c->pid) + ") survived SIGKILL; giving up on it");
          c->state = ProcessState::stopped;
          c->stopped_cleanly = false;
          c->pid = -1;
          stop_queue.pop_front();
          changed();
          continue;
        }
      }
      return;
    }
  }

  void run_restarts(SteadyTime now) {
    if (stop_all_depth > 0) return;
    for (auto& c : children) {
      if (c->state != ProcessState::backoff || now < c->restart_at || stop_in_progress(*c)) continue;
      ++c->restarts;
      Status s = spawn(*c);
      if (!s) {
        c->state = ProcessState::failed;
        if (s.error().code != "exec_failed") say(c->spec.name + " failed: " + s.error().message);
        changed();
      }
    }
  }

  void handle_starts() {
    while (!start_queue.empty()) {
      auto req = std::move(start_queue.front());
      start_queue.pop_front();
      Child* c = find(req->spec.name);
      if (c && !is_terminal(c->state)) {
        req->done.set_value(make_error("already_running", req->spec.name + " is already running"));
        continue;
      }
      if (!c) {
        children.push_back(std::make_unique<Child>());
        c = children.back().get();
      }
      c->spec = req->spec;
      c->path = req->path;
      c->restarts = 0;
      c->streak = 0;
      c->last_exit.reset();
      Status s = spawn(*c);
      if (!s) {
        c->state = ProcessState::failed;
        changed();
      }
      req->done.set_value(std::move(s));
    }
  }

  int poll_timeout_ms(SteadyTime now) const {
    int64_t ms = kTickMs;
    auto until = [&](SteadyTime t) {
      const int64_t d = (t - now).ns / 1'000'000;
      ms = std::clamp<int64_t>(d, 0, ms);
    };
    for (const auto& c : children) {
      if (c->state == ProcessState::backoff) until(c->restart_at);
      if (c->state == ProcessState::stopping) until(c->stop_deadline);
    }
    return static_cast<int>(ms);
  }

  void emit(std::vector<Line>& lines) {
    for (auto& l : lines) {
      if (opts.out_fd >= 0) write_all(opts.out_fd, "[" + l.name + "] " + l.text + "\n");
      if (l.log >= 0) write_all(l.log, l.text + "\n");
      if (opts.on_line) opts.on_line(l.name, l.text);
    }
    lines.clear();
  }

  void loop() {
    std::vector<Line> lines;
    std::vector<pollfd> fds;
    std::vector<Child*> owners;
    for (;;) {
      int timeout = kTickMs;
      {
        std::unique_lock lk(mu);
        const SteadyTime now = SteadyTime::now();
        reap(now);
        handle_starts();
        run_stop_queue(now);
        run_restarts(now);
        bool live = false;
        for (const auto& c : children) live = live || c->pid > 0;
        // Emitted under mu, so that whoever sees a state change also sees every line
        // (and supervisor message) that preceded it.
        lines.swap(pending);
        emit(lines);
        if (quit && !live && start_queue.empty()) return;
        fds.clear();
        owners.clear();
        fds.push_back({wake[0], POLLIN, 0});
        owners.push_back(nullptr);
        for (auto& c : children) {
          if (c->out >= 0) {
            fds.push_back({c->out, POLLIN, 0});
            owners.push_back(c.get());
          }
        }
        timeout = poll_timeout_ms(now);
      }
      const int n = ::poll(fds.data(), fds.size(), timeout);
      if (n <= 0) continue;
      if (fds[0].revents & POLLIN) {
        char buf[64];
        while (::read(wake[0], buf, sizeof buf) > 0) {
        }
      }
      std::lock_guard lk(mu);
      for (size_t i = 1; i < fds.size(); ++i) {
        if (fds[i].revents & (POLLIN | POLLHUP | POLLERR)) drain(*owners[i]);
      }
      lines.swap(pending);
      emit(lines);
    }
  }
};

Supervisor::Supervisor(SupervisorOptions opts) : impl_(std::make_unique<Impl>(std::move(opts))) {}

Supervisor::~Supervisor() {
  stop_all();
  impl_.reset();
}

Status Supervisor::start(const ProcessSpec& spec) {
  auto path = resolve_command(spec.command, impl_->opts.bin_dir);
  if (!path) return make_error(path.error().code, spec.name + ": " + path.error().message, spec.name);
  if (spec.name.empty() || spec.name.find('/') != std::string::npos) {
    return make_error("invalid", "invalid process name '" + spec.name + "'", spec.name);
  }
  auto req = std::make_unique<Impl::StartRequest>();
  req->spec = spec;
  req->path = path.value();
  auto fut = req->done.get_future();
  {
    std::lock_guard lk(impl_->mu);
    impl_->start_queue.push_back(std::move(req));
  }
  impl_->poke();
  return fut.get();
}

Status Supervisor::stop(const std::string& name) {
  std::unique_lock lk(impl_->mu);
  if (!impl_->find(name)) return make_error("unknown", "no process named '" + name + "'", name);
  impl_->stop_queue.push_back(name);
  impl_->changed();
  impl_->poke();
  impl_->cv.wait(lk, [&] {
    const auto* c = impl_->find(name);
    return is_terminal(c->state) &&
           std::find(impl_->stop_queue.begin(), impl_->stop_queue.end(), name) == impl_->stop_queue.end();
  });
  return Ok{};
}

void Supervisor::stop_all() {
  std::unique_lock lk(impl_->mu);
  ++impl_->stop_all_depth;
  for (auto it = impl_->children.rbegin(); it != impl_->children.rend(); ++it) {
    if (!is_terminal((*it)->state)) impl_->stop_queue.push_back((*it)->spec.name);
  }
  impl_->changed();
  impl_->poke();
  impl_->cv.wait(lk, [&] {
    if (!impl_->stop_queue.empty()) return false;
    for (const auto& c : impl_->children) {
      if (!is_terminal(c->state)) return false;
    }
    return true;
  });
  --impl_->stop_all_depth;
}

std::optional<ExitStatus> Supervisor::wait_for_exit(const std::string& name, Duration timeout) {
  std::unique_lock lk(impl_->mu);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::nanoseconds(timeout.ns);
  const bool ok = impl_->cv.wait_until(lk, deadline, [&] {
    const auto* c = impl_->find(name);
    return !c || is_terminal(c->state);
  });
  const auto* c = impl_->find(name);
  if (!ok || !c) return std::nullopt;
  return c->last_exit;
}

bool Supervisor::wait_for_change(Duration timeout) {
  std::unique_lock lk(impl_->mu);
  const uint64_t g = impl_->generation;
  return impl_->cv.wait_for(lk, std::chrono::nanoseconds(timeout.ns), [&] { return impl_->generation != g; });
}

ProcessStatus Supervisor::Impl::snapshot(const Child& c) {
  ProcessStatus s;
  s.name = c.spec.name;
  s.state = c.state;
  s.pid = c.pid;
  s.restarts = c.restarts;
  s.streak = c.streak;
  s.last_exit = c.last_exit;
  s.killed = c.killed;
  s.stopped_cleanly = c.stopped_cleanly;
  return s;
}

std::optional<ProcessStatus> Supervisor::status(const std::string& name) const {
  std::lock_guard lk(impl_->mu);
  const auto* c = impl_->find(name);
  if (!c) return std::nullopt;
  return Impl::snapshot(*c);
}

std::vector<ProcessStatus> Supervisor::statuses() const {
  std::lock_guard lk(impl_->mu);
  std::vector<ProcessStatus> out;
  for (const auto& c : impl_->children) out.push_back(Impl::snapshot(*c));
  return out;
}

}  // namespace pitsense::launch
