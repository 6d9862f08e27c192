// pitsense-decode cola|nmea|sync FILE|-  [--reference-year YYYY] [--no-values]
// Prints one JSON object per telegram / sentence / frame, an error object (with its byte
// offset) per bad record, then a summary line. Exit: 0 all good, 1 bad records seen, 2 usage/IO.
#include <cstdio>
#include <cstring>
#include <ctime>
#include <iostream>
#include <string>

#include "decode_json.hpp"

namespace {

int usage() {
  std::cerr << "usage: pitsense-decode cola|nmea|sync FILE|- [--reference-year YYYY] [--no-values]\n"
               "  cola: CoLa-A/B byte stream (e.g. a TCP capture); nmea: NMEA 0183 / NovAtel ASCII lines;\n"
               "  sync: concatenated pitsense sync frames. '-' reads standard input.\n"
               "  --reference-year: centre of the 2-digit-year window for RMC dates (default: this year).\n"
               "  --no-values: omit the per-beam value arrays of scan data.\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) return usage();
  const std::string kind = argv[1];
  const std::string path = argv[2];
  int reference_year = 0;
  bool values = true;
  for (int i = 3; i < argc; ++i) {
    if (std::strcmp(argv[i], "--reference-year") == 0 && i + 1 < argc) {
      reference_year = std::atoi(argv[++i]);
    } else if (std::strcmp(argv[i], "--no-values") == 0) {
      values = false;
    } else {
      return usage();
    }
  }
  if (reference_year == 0) {
    const std::time_t now = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&now, &tm);
    reference_year = tm.tm_year + 1900;
  }
  if (kind != "cola" && kind != "nmea" && kind != "sync") return usage();
  std::FILE* in = path == "-" ? stdin : std::fopen(path.c_str(), "rb");
  if (!in) {
    std::cerr << "pitsense-decode: cannot open " << path << ": " << std::strerror(errno) << "\n";
    return 2;
  }
  pitsense::decode::Summary summary;
  auto emit = [&](const nlohmann::json& j) {
    if (!values && j.contains("channels")) {
      nlohmann::json k = j;
      for (auto& c : k["channels"]) c.erase("values");
      std::cout << k.dump() << '\n';
      return;
    }
    if (!values && j.contains("payload") && j["payload"].contains("channels")) {
      nlohmann::json k = j;
      for (auto& c : k["payload"]["channels"]) c.erase("values");
      std::cout << k.dump() << '\n';
      return;
    }
    std::cout << j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << '\n';
  };
  pitsense::decode::ColaWalker cola(emit, summary);
  pitsense::decode::NmeaWalker nmea(emit, summary, reference_year);
  pitsense::decode::SyncWalker sync(emit, summary);
  std::vector<uint8_t> buf(1 << 16);
  for (;;) {
    const std::size_t n = std::fread(buf.data(), 1, buf.size(), in);
    if (n == 0) break;
    const std::span<const uint8_t> chunk(buf.data(), n);
    if (kind == "cola") cola.push(chunk);
    else if (kind == "nmea") nmea.push(chunk);
    else sync.push(chunk);
  }
  const bool io_error = std::ferror(in) != 0;
  if (in != stdin) std::fclose(in);
  if (kind == "cola") cola.finish();
  else if (kind == "nmea") nmea.finish();
  else sync.finish();
  std::cout << summary.to_json().dump() << '\n';
  if (io_error) {
    std::cerr << "pitsense-decode: read error on " << path << "\n";
    return 2;
  }
  return summary.bad_total() > 0 ? 1 : 0;
}
