// OVERVIEW
// Raw capture files (pitsense/codec/capture.hpp, docs/capture.md) on disk. A device-facing
// service opens one CaptureFile per stream when started with `--capture DIR` (or
// PITSENSE_CAPTURE_DIR) and appends every chunk it reads from the device or writes to it, with
// the host's UTC and monotonic clocks at that moment. One thread writes a file; each record is
// one write(2), so a killed service leaves at most its last record cut short, which the reader
// reports and skips.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "pitsense/codec/capture.hpp"
#include "pitsense/core/result.hpp"

namespace pitsense::io {

class CaptureFile {
 public:
  /// Creates DIR (and parents) and DIR/<header.name>.pscap. An existing capture of the same
  /// stream (kind, name, endpoint) is continued, cut back to its last complete record; any
  /// other file of that name is replaced. Errors name the path and errno text.
  static Result<CaptureFile> create(const std::string& dir, const codec::capture::StreamHeader& header);
  CaptureFile(CaptureFile&&) noexcept;
  CaptureFile& operator=(CaptureFile&&) noexcept;
  CaptureFile(const CaptureFile&) = delete;
  CaptureFile& operator=(const CaptureFile&) = delete;
  ~CaptureFile();

  /// One record stamped now. A failed write (disk full) is returned and counted, never thrown.
  Status write(codec::capture::Direction d, std::span<const uint8_t> bytes);
  [[nodiscard]] uint64_t records() const { return records_; }
  [[nodiscard]] uint64_t bytes() const { return bytes_; }
  [[nodiscard]] uint64_t errors() const { return errors_; }
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  CaptureFile(int fd, std::string path) : fd_(fd), path_(std::move(path)) {}
  int fd_ = -1;
  std::string path_;
  uint64_t records_ = 0, bytes_ = 0, errors_ = 0;
  std::vector<uint8_t> buf_;
};

/// The directory a service captures into: `flag` when given, else $PITSENSE_CAPTURE_DIR, else none.
[[nodiscard]] std::optional<std::string> capture_dir(const std::optional<std::string>& flag);

/// Reads and decodes one capture file. Errors: the file's (path named), or the decoder's
/// (`where` = "PATH: byte N").
[[nodiscard]] Result<codec::capture::Capture> read_capture(const std::string& path);

}  // namespace pitsense::io
