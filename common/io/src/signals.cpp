#include "pitsense/io/signals.hpp"

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <mutex>

namespace pitsense::io {

namespace {
std::atomic<bool> g_shutdown{false};
int g_pipe[2] = {-1, -1};  // self-pipe: the handler writes, wait_for_shutdown polls

void on_signal(int) {
  g_shutdown.store(true);
  if (g_pipe[1] >= 0) {
    const char c = 1;
    [[maybe_unused]] auto n = ::write(g_pipe[1], &c, 1);
  }
}
}  // namespace

void install_shutdown_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (::pipe2(g_pipe, O_CLOEXEC | O_NONBLOCK) != 0) g_pipe[0] = g_pipe[1] = -1;
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
    std::signal(SIGPIPE, SIG_IGN);
  });
}

bool shutdown_requested() { return g_shutdown.load(); }

void request_shutdown() { on_signal(0); }

bool wait_for_shutdown(int timeout_ms) {
  if (g_shutdown.load()) return true;
  if (g_pipe[0] < 0) {
    ::usleep(static_cast<useconds_t>(timeout_ms < 0 ? 100000 : timeout_ms * 1000));
    return g_shutdown.load();
  }
  pollfd p{g_pipe[0], POLLIN, 0};
  ::poll(&p, 1, timeout_ms);
  return g_shutdown.load();
}

}  // namespace pitsense::io
