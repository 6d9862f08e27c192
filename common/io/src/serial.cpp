#include "pitsense/io/serial.hpp"

#include <fcntl.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

namespace pitsense::io {

namespace {
speed_t to_speed(int baud) {
  switch (baud) {
    case 4800: return B4800;
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 921600: return B921600;
    default: return 0;
  }
}

void make_raw(int fd, speed_t speed) {
  termios t{};
  if (tcgetattr(fd, &t) != 0) return;  // not a tty (a FIFO or file): nothing to set
  cfmakeraw(&t);
  if (speed != 0) {
    cfsetispeed(&t, speed);
    cfsetospeed(&t, speed);
  }
  t.c_cc[VMIN] = 0;
  t.c_cc[VTIME] = 0;
  tcsetattr(fd, TCSANOW, &t);
}
}  // namespace

Result<SerialPort> SerialPort::open(const std::string& device, int baud) {
  const speed_t speed = to_speed(baud);
  if (speed == 0) {
    return make_error("bad_baud", "baud " + std::to_string(baud) +
                                      " not one of 4800 9600 19200 38400 57600 115200 230400 "
                                      "460800 921600");
  }
  Fd fd(::open(device.c_str(), O_RDWR | O_NOCTTY | O_CLOEXEC));
  if (!fd.valid()) {
    return make_error("open_failed", "open " + device + ": " + std::strerror(errno));
  }
  make_raw(fd.get(), speed);
  return SerialPort(std::move(fd));
}

Result<size_t> SerialPort::read(std::span<uint8_t> buf, int timeout_ms) {
  auto ready = wait_readable(fd_.get(), timeout_ms);
  if (!ready) return ready.error();
  if (!ready.value()) return size_t{0};
  const ssize_t n = ::read(fd_.get(), buf.data(), buf.size());
  if (n < 0) {
    if (errno == EINTR || errno == EAGAIN) return size_t{0};
    return make_error("read_failed", std::string("serial read: ") + std::strerror(errno));
  }
  if (n == 0) return make_error("eof", "serial device closed");
  return static_cast<size_t>(n);
}

Status SerialPort::write_all(std::span<const uint8_t> data) {
  size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::write(fd_.get(), data.data() + done, data.size() - done);
    if (n < 0) {
      if (errno == EINTR || errno == EAGAIN) continue;
      return make_error("write_failed", std::string("serial write: ") + std::strerror(errno));
    }
    done += static_cast<size_t>(n);
  }
  return Ok{};
}

Result<Pty> open_pty() {
  Fd master(::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC));
  if (!master.valid() || grantpt(master.get()) != 0 || unlockpt(master.get()) != 0) {
    return make_error("pty_failed", std::string("posix_openpt: ") + std::strerror(errno));
  }
  const char* name = ptsname(master.get());
  if (name == nullptr) return make_error("pty_failed", "ptsname failed");
  make_raw(master.get(), 0);
  return Pty{std::move(master), name};
}

}  // namespace pitsense::io
