// Helpers for the launch integration tests: temp dirs, record files written by
// launch_test_child, /proc liveness, running a program with a deadline.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace launch_test {

inline std::string temp_dir(const std::string& tag) {
  std::string tmpl = (std::filesystem::temp_directory_path() / ("pitsense-launch-" + tag + "-XXXXXX")).string();
  if (!::mkdtemp(tmpl.data())) return "/tmp";
  return tmpl;
}

inline std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

struct Record {
  std::string name, what;
  int pid = 0;
  long long mono_ns = 0;
};

inline std::vector<Record> records(const std::string& path) {
  std::vector<Record> out;
  std::istringstream in(slurp(path));
  Record r;
  while (in >> r.name >> r.what >> r.pid >> r.mono_ns) out.push_back(r);
  return out;
}

inline std::vector<Record> records_of(const std::string& path, const std::string& what) {
  std::vector<Record> out;
  for (auto& r : records(path)) {
    if (r.what == what) out.push_back(r);
  }
  return out;
}

/// True while /proc/<pid> exists and is not a zombie.
inline bool pid_alive(int pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  if (!in) return false;
  std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto close_paren = s.rfind(')');
  if (close_paren == std::string::npos || close_paren + 2 >= s.size()) return false;
  const char state = s[close_paren + 2];
  return state != 'Z' && state != 'X';
}

/// Polls `pred` every 10 ms until true or `timeout_s` passes.
template <class F>
bool eventually(F pred, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return pred();
}

/// A program started with stdout/stderr into files.
struct Proc {
  pid_t pid = -1;
  std::string out, err;  // file paths
};

inline Proc spawn(const std::vector<std::string>& argv, const std::string& dir,
                  const std::string& cwd = "") {
  Proc p;
  p.out = dir + "/stdout.txt";
  p.err = dir + "/stderr.txt";
  std::vector<char*> args;
  std::vector<std::string> copy = argv;
  for (auto& a : copy) args.push_back(a.data());
  args.push_back(nullptr);
  p.pid = ::fork();
  if (p.pid == 0) {
    const int o = ::open(p.out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = ::open(p.err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(o, 1);
    ::dup2(e, 2);
    if (!cwd.empty() && ::chdir(cwd.c_str()) != 0) ::_exit(126);
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  return p;
}

/// Waits for `p` up to `timeout_s`; SIGKILLs it on timeout. Returns the wait status, or -1
/// on timeout.
inline int wait_proc(const Proc& p, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int st = 0;
  while (std::chrono::steady_clock::now() < end) {
    if (::waitpid(p.pid, &st, WNOHANG) == p.pid) return st;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ::kill(p.pid, SIGKILL);
  ::waitpid(p.pid, &st, 0);
  return -1;
}

/// Runs argv to completion (bounded); returns the exit code, -1 on timeout or signal.
inline int run(const std::vector<std::string>& argv, const std::string& dir, double timeout_s = 10,
               const std::string& cwd = "") {
  const int st = wait_proc(spawn(argv, dir, cwd), timeout_s);
  return st >= 0 && WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

}  // namespace launch_test
