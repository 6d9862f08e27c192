// Decode throughput: telegrams/s (items_per_second) and MB/s (bytes_per_second) on one core.
// Requirement: > 200 x the sensor rate (2 LiDARs x 50 Hz = 100 telegrams/s) -> > 20,000 /s.
#include <benchmark/benchmark.h>

#include <fstream>
#include <iterator>
#include <string>

#include "cola_synth.hpp"
#include "pitsense/codec/cola.hpp"
#include "pitsense/codec/nmea.hpp"
#include "pitsense/codec/sync.hpp"

namespace cola = pitsense::codec::cola;
namespace nmea = pitsense::codec::nmea;

namespace {

std::string read(const std::string& rel) {
  std::ifstream f(std::string(PITSENSE_FIXTURES_DIR) + "/" + rel, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

/// The first real LMS511 frame: 1141 beams, DIST1 16-bit + RSSI1 8-bit (offset 1961, 3553 B).
std::vector<uint8_t> real_lms511_frame() {
  const auto s = read("sick/20210302_lms511.tcp.bin");
  if (s.size() < 1961 + 3553) return {};
  return {s.begin() + 1961, s.begin() + 1961 + 3553};
}

void run_scandata(benchmark::State& state, const std::vector<uint8_t>& t) {
  if (t.empty() || !cola::decode_scandata(t).ok()) {
    state.SkipWithError("telegram does not decode");
    return;
  }
  for (auto _ : state) {
    auto r = cola::decode_scandata(t);
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(state.iterations());
  state.SetBytesProcessed(state.iterations() * static_cast<int64_t>(t.size()));
}

void BM_ColaB_1Echo_Rssi_1141(benchmark::State& state) { run_scandata(state, real_lms511_frame()); }
void BM_ColaA_1Echo_Rssi_1141(benchmark::State& state) {
  const auto b = real_lms511_frame();
  auto s = cola::decode_scandata(b);
  run_scandata(state, s.ok() ? cola::encode_scandata(*s, cola::Dialect::A) : std::vector<uint8_t>{});
}
void BM_ColaB_5Echo_Rssi_1141(benchmark::State& state) {
  run_scandata(state, cola::encode_scandata(codec_test::multi_echo_scan(1141, false), cola::Dialect::B));
}
void BM_ColaA_5Echo_Rssi_1141(benchmark::State& state) {
  run_scandata(state, cola::encode_scandata(codec_test::multi_echo_scan(1141, false), cola::Dialect::A));
}

void BM_ColaFramer_Lms511Stream(benchmark::State& state) {
  const auto s = read("sick/20210302_lms511.tcp.bin");
  const std::span<const uint8_t> bytes(reinterpret_cast<const uint8_t*>(s.data()), s.size());
  int64_t telegrams = 0;
  for (auto _ : state) {
    cola::Framer f;
    for (std::size_t at = 0; at < bytes.size(); at += 1448) {
      f.push(bytes.subspan(at, std::min<std::size_t>(1448, bytes.size() - at)));
      while (auto r = f.pop()) ++telegrams;
    }
  }
  state.SetItemsProcessed(telegrams);
  state.SetBytesProcessed(state.iterations() * static_cast<int64_t>(s.size()));
}

void BM_SyncDecode_Lms511Frame(benchmark::State& state) {
  pitsense::codec::sync::Frame f;
  f.payload = real_lms511_frame();
  const auto d = *pitsense::codec::sync::encode(f);
  for (auto _ : state) {
    auto r = pitsense::codec::sync::decode(d);
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(state.iterations());
  state.SetBytesProcessed(state.iterations() * static_cast<int64_t>(d.size()));
}

void BM_Nmea_RtkLog_Lines(benchmark::State& state) {
  const auto text = read("nmea/nmea-rtk.log");
  std::vector<std::string> lines;
  nmea::LineSplitter sp;
  sp.push(std::string_view(text));
  while (auto l = sp.pop()) {
    if (l->ok() && (*l)->text[0] == '$') lines.push_back((*l)->text);
  }
  int64_t bytes = 0;
  for (const auto& l : lines) bytes += static_cast<int64_t>(l.size());
  for (auto _ : state) {
    for (const auto& l : lines) {
      auto r = nmea::decode(l);
      benchmark::DoNotOptimize(r);
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(lines.size()));
  state.SetBytesProcessed(state.iterations() * bytes);
}

}  // namespace

BENCHMARK(BM_ColaB_1Echo_Rssi_1141);
BENCHMARK(BM_ColaA_1Echo_Rssi_1141);
BENCHMARK(BM_ColaB_5Echo_Rssi_1141);
BENCHMARK(BM_ColaA_5Echo_Rssi_1141);
BENCHMARK(BM_ColaFramer_Lms511Stream);
BENCHMARK(BM_SyncDecode_Lms511Frame);
BENCHMARK(BM_Nmea_RtkLog_Lines);
BENCHMARK_MAIN();
