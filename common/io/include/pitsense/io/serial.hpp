// Serial devices (NMEA from a receiver) and pseudo-terminals (the simulator's serial option).
#pragma once

#include <span>
#include <string>

#include "pitsense/core/result.hpp"
#include "pitsense/io/socket.hpp"

namespace pitsense::io {

/// An open serial device in raw mode at `baud` (e.g. 115200), or a pty slave.
class SerialPort {
 public:
  static Result<SerialPort> open(const std::string& device, int baud);
  Result<size_t> read(std::span<uint8_t> buf, int timeout_ms);
  Status write_all(std::span<const uint8_t> data);
  [[nodiscard]] int fd() const { return fd_.get(); }

 private:
  explicit SerialPort(Fd fd) : fd_(std::move(fd)) {}
  Fd fd_;
};

/// A pseudo-terminal pair: write NMEA to `master`, a reader opens `slave_path`.
struct Pty {
  Fd master;
  std::string slave_path;
};
Result<Pty> open_pty();

}  // namespace pitsense::io
