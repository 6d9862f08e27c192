#include "pitsense/io/capture.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <utility>

#include "pitsense/core/time.hpp"

namespace pitsense::io {
namespace cap = codec::capture;

namespace {

/// codec::capture::check of a file, mapped rather than read: a capture continued after a
/// restart may be large, and only its structure is needed.
Result<cap::Capture> check_capture(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return make_error("capture_open", "cannot open " + path + ": " + std::strerror(errno), path);
  struct stat st {};
  if (::fstat(fd, &st) != 0 || st.st_size <= 0) {
    ::close(fd);
    return make_error("capture_open", "cannot map " + path, path);
  }
  const auto size = static_cast<size_t>(st.st_size);
  void* m = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE, fd, 0);
  ::close(fd);
  if (m == MAP_FAILED) return make_error("capture_open", "cannot map " + path + ": " + std::strerror(errno), path);
  auto c = cap::check(std::span<const uint8_t>(static_cast<const uint8_t*>(m), size));
  ::munmap(m, size);
  return c;
}

}  // namespace

Result<CaptureFile> CaptureFile::create(const std::string& dir, const cap::StreamHeader& header) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return make_error("capture_dir", "cannot create " + dir + ": " + ec.message(), dir);
  auto head = cap::encode_header(header);
  if (!head.ok()) return head.error();
  const std::string path = dir + "/" + header.name + ".pscap";
  // A service restarted on the same folder (a supervisor's restart) continues its stream: the
  // file is kept when it is a capture of the same stream, cut back to its last complete record
  // if the earlier process died mid-write. Anything else at that path is replaced.
  bool append = false;
  if (std::filesystem::exists(path, ec)) {
    auto old = check_capture(path);
    if (old.ok() && old->header.kind == header.kind && old->header.name == header.name &&
        old->header.endpoint == header.endpoint) {
      append = true;
      if (old->truncated_at) std::filesystem::resize_file(path, *old->truncated_at, ec);
      if (ec) return make_error("capture_open", "cannot repair " + path + ": " + ec.message(), path);
    }
  }
  const int flags = O_WRONLY | O_CREAT | O_CLOEXEC | (append ? O_APPEND : O_TRUNC);
  const int fd = ::open(path.c_str(), flags, 0644);
  if (fd < 0) return make_error("capture_open", "cannot create " + path + ": " + std::strerror(errno), path);
  CaptureFile f(fd, path);
  if (append) return f;
  const auto& h = head.value();
  if (::write(fd, h.data(), h.size()) != static_cast<ssize_t>(h.size())) {
    return make_error("capture_write", "cannot write " + path + ": " + std::strerror(errno), path);
  }
  return f;
}

CaptureFile::CaptureFile(CaptureFile&& o) noexcept
    : fd_(std::exchange(o.fd_, -1)), path_(std::move(o.path_)), records_(o.records_), bytes_(o.bytes_),
      errors_(o.errors_) {}

CaptureFile& CaptureFile::operator=(CaptureFile&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(o.fd_, -1);
    path_ = std::move(o.path_);
    records_ = o.records_;
    bytes_ = o.bytes_;
    errors_ = o.errors_;
  }
  return *this;
}

CaptureFile::~CaptureFile() {
  if (fd_ >= 0) ::close(fd_);
}

Status CaptureFile::write(cap::Direction d, std::span<const uint8_t> data) {
  buf_.clear();
  const int64_t utc = std::chrono::duration_cast<std::chrono::nanoseconds>(
                          std::chrono::system_clock::now().time_since_epoch())
                          .count();
  const int64_t mono = SteadyTime::now().ns;
  if (auto st = cap::append_record(buf_, utc, mono, d, data); !st.ok()) {
    ++errors_;
    return st;
  }
  size_t done = 0;
  while (done < buf_.size()) {
    const ssize_t n = ::write(fd_, buf_.data() + done, buf_.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      ++errors_;
      return make_error("capture_write", "cannot write " + path_ + ": " + std::strerror(errno), path_);
    }
    done += static_cast<size_t>(n);
  }
  ++records_;
  bytes_ += data.size();
  return Ok{};
}

std::optional<std::string> capture_dir(const std::optional<std::string>& flag) {
  if (flag && !flag->empty()) return flag;
  if (const char* e = std::getenv("PITSENSE_CAPTURE_DIR"); e && *e) return std::string(e);
  return std::nullopt;
}

Result<cap::Capture> read_capture(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error("capture_open", "cannot open " + path + ": " + std::strerror(errno), path);
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto c = cap::decode(bytes);
  if (!c.ok()) {
    Error e = c.error();
    e.where = path + ": " + e.where;
    return e;
  }
  return c;
}

}  // namespace pitsense::io
