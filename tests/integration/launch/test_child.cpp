// A process for the supervisor tests. Options:
//   --name N         name used in the record file (default "child")
//   --print K        print "line 0".."line K-1" on stdout and "stderr line" on stderr
//   --record FILE    append "<name> start <pid> <monotonic ns>" at start and
//                    "<name> term <pid> <monotonic ns>" on SIGTERM (one write() each)
//   --exit CODE      exit with CODE after --after-ms
//   --crash segv|abort  crash after --after-ms
//   --after-ms MS    delay for --exit/--crash (default 0)
//   --ignore-term    keep running after SIGTERM
//   --grandchild     fork a child that ignores SIGTERM and sleeps; records "<name> grandchild <pid>"
//   --max-s S        safety: exit 4 after S seconds whatever happens (default 20)
// Without --exit/--crash it runs until SIGTERM (exit 0) or --max-s.
#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>

namespace {
const char* g_name = "child";
const char* g_record = nullptr;
bool g_ignore_term = false;

long long mono_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<long long>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

void record(const char* what, int pid) {  // async-signal-safe enough: snprintf on a stack buffer
  if (!g_record) return;
  char buf[256];
  const int n = std::snprintf(buf, sizeof buf, "%s %s %d %lld\n", g_name, what, pid, mono_ns());
  const int fd = ::open(g_record, O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) return;
  [[maybe_unused]] ssize_t w = ::write(fd, buf, static_cast<size_t>(n));
  ::close(fd);
}

void on_term(int) {
  record("term", ::getpid());
  if (!g_ignore_term) ::_exit(0);
}

void sleep_ms(long ms) {
  timespec ts{ms / 1000, (ms % 1000) * 1000000L};
  while (nanosleep(&ts, &ts) != 0) {
  }
}
}  // namespace

int main(int argc, char** argv) {
  int print = 0, exit_code = -1;
  long after_ms = 0, max_s = 20;
  std::string crash;
  bool grandchild = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&] { return i + 1 < argc ? argv[++i] : ""; };
    if (a == "--name") g_name = next();
    else if (a == "--print") print = std::atoi(next());
    else if (a == "--record") g_record = next();
    else if (a == "--exit") exit_code = std::atoi(next());
    else if (a == "--crash") crash = next();
    else if (a == "--after-ms") after_ms = std::atol(next());
    else if (a == "--ignore-term") g_ignore_term = true;
    else if (a == "--grandchild") grandchild = true;
    else if (a == "--max-s") max_s = std::atol(next());
    else {
      std::fprintf(stderr, "test_child: bad argument %s\n", a.c_str());
      return 64;
    }
  }
  struct sigaction sa {};
  sa.sa_handler = on_term;
  sigaction(SIGTERM, &sa, nullptr);
  record("start", ::getpid());
  for (int i = 0; i < print; ++i) std::printf("line %d\n", i);
  std::fflush(stdout);
  if (print > 0) std::fprintf(stderr, "stderr line\n");
  if (const char* v = std::getenv("TEST_CHILD_ECHO")) std::printf("env %s\n", v);
  std::fflush(stdout);
  if (grandchild) {
    const pid_t g = ::fork();
    if (g == 0) {
      ::signal(SIGTERM, SIG_IGN);
      record("grandchild", ::getpid());
      sleep_ms(max_s * 1000);
      ::_exit(4);
    }
  }
  if (exit_code >= 0 || !crash.empty()) {
    sleep_ms(after_ms);
    // Default dispositions first: sanitizers install handlers that would turn the crash
    // into an ordinary exit.
    if (crash == "segv") {
      ::signal(SIGSEGV, SIG_DFL);
      ::raise(SIGSEGV);
    }
    if (crash == "abort") {
      ::signal(SIGABRT, SIG_DFL);
      std::abort();
    }
    return exit_code;
  }
  for (long t = 0; t < max_s * 10; ++t) sleep_ms(100);
  return 4;
}
