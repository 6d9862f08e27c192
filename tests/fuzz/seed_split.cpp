// fuzz_seed_split OUT_DIR KIND FILE...: writes one seed file per CoLa telegram (KIND cola),
// per line (KIND nmea), or per sync frame built around each telegram (KIND sync).
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "pitsense/codec/cola.hpp"
#include "pitsense/codec/nmea.hpp"
#include "pitsense/codec/sync.hpp"

namespace {
int n = 0;
void put(const std::string& dir, const std::string& tag, const void* d, std::size_t len) {
  std::ofstream(dir + "/" + tag + "_" + std::to_string(n++), std::ios::binary)
      .write(static_cast<const char*>(d), static_cast<std::streamsize>(len));
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: fuzz_seed_split OUT_DIR cola|nmea|sync FILE...\n");
    return 2;
  }
  const std::string out = argv[1], kind = argv[2];
  for (int i = 3; i < argc; ++i) {
    std::ifstream in(argv[i], std::ios::binary);
    const std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (kind == "nmea") {
      pitsense::codec::nmea::LineSplitter s;
      s.push(std::string_view(data));
      for (int k = 0; k < 100000; ++k) {
        auto l = s.pop();
        if (!l) break;
        if (l->ok()) put(out, "line", (*l)->text.data(), (*l)->text.size());
      }
      continue;
    }
    pitsense::codec::cola::Framer f;
    f.push(std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(data.data()), data.size()));
    int kept = 0;
    for (int k = 0; k < 100000; ++k) {
      auto r = f.pop();
      if (!r) break;
      if (!r->ok()) continue;
      const auto& b = (*r)->bytes;
      if (kind == "cola") {
        if (kept++ < 40) put(out, "telegram", b.data(), b.size());
      } else {
        pitsense::codec::sync::Frame fr;
        fr.sequence = static_cast<uint32_t>(k);
        fr.payload = b;
        auto e = pitsense::codec::sync::encode(fr);
        if (e.ok() && kept++ < 20) put(out, "frame", e->data(), e->size());
      }
    }
  }
  return 0;
}
