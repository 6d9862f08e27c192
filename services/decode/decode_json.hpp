// JSON views of every decoded codec type (one object per telegram / sentence / frame) and the
// three capture walkers used by pitsense-decode. The walkers take bytes, not files.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <span>
#include <string>

#include "pitsense/codec/cola.hpp"
#include "pitsense/codec/nmea.hpp"
#include "pitsense/codec/sync.hpp"

namespace pitsense::decode {

nlohmann::json to_json(const codec::cola::ScanData& s);
nlohmann::json to_json(const codec::cola::Command& c);
nlohmann::json to_json(const codec::nmea::Sentence& s);
nlohmann::json to_json(const codec::sync::Frame& f);

/// Counts of good and bad records by kind, for the summary line.
struct Summary {
  std::map<std::string, uint64_t> good;
  std::map<std::string, uint64_t> bad;
  [[nodiscard]] uint64_t bad_total() const;
  [[nodiscard]] nlohmann::json to_json() const;
};

using Emit = std::function<void(const nlohmann::json&)>;

/// Incremental walkers: push bytes as they are read, call finish() at end of input.
class ColaWalker {
 public:
  ColaWalker(Emit emit, Summary& summary) : emit_(std::move(emit)), sum_(summary) {}
  void push(std::span<const uint8_t> bytes);
  void finish();

 private:
  void drain();
  Emit emit_;
  Summary& sum_;
  codec::cola::Framer framer_;
};

class NmeaWalker {
 public:
  NmeaWalker(Emit emit, Summary& summary, int reference_year)
      : emit_(std::move(emit)), sum_(summary), time_(reference_year) {}
  void push(std::span<const uint8_t> bytes);
  void finish();

 private:
  void handle(const codec::nmea::LineSplitter::Line& line);
  void drain();
  Emit emit_;
  Summary& sum_;
  codec::nmea::LineSplitter lines_;
  codec::nmea::TimeAssembler time_;
};

/// A file of concatenated sync frames (as a capture tool writes the datagrams).
class SyncWalker {
 public:
  SyncWalker(Emit emit, Summary& summary) : emit_(std::move(emit)), sum_(summary) {}
  void push(std::span<const uint8_t> bytes);
  void finish();

 private:
  void drain(bool at_end);
  Emit emit_;
  Summary& sum_;
  std::vector<uint8_t> buf_;
  uint64_t base_ = 0;
};

}  // namespace pitsense::decode
