// SIGINT/SIGTERM handling for services: handlers set a flag that loops poll.
#pragma once

namespace pitsense::io {

/// Installs SIGINT/SIGTERM handlers (once) and ignores SIGPIPE.
void install_shutdown_handlers();
/// True once SIGINT or SIGTERM arrived.
bool shutdown_requested();
/// Blocks until a shutdown signal arrives or `timeout_ms` passes (<0: forever). True if signalled.
bool wait_for_shutdown(int timeout_ms);
/// Requests shutdown from inside the process (e.g. fatal error in a callback).
void request_shutdown();

}  // namespace pitsense::io
