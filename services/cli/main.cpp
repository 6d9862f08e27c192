// pitsense: the git-style dispatcher. `pitsense <sub> args...` execs pitsense-<sub> from the
// directory holding this binary (resolved via /proc/self/exe, so symlinks and PATH do not
// matter), passing the arguments through. `pitsense`, `pitsense --help`, `pitsense help`
// list the subcommands found there. An unknown subcommand exits 2.
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <map>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

constexpr int kExitUsage = 2;
constexpr int kExitExecFailed = 127;

const std::map<std::string, std::string>& known() {
  static const std::map<std::string, std::string> k = {
      {"demo", "run the full pipeline on the simulated shovel"},
      {"launch", "start and supervise services from a launch file"},
      {"eval", "measure object heights in a PCD against a scene"},
      {"decode", "decode CoLa/NMEA/sync captures to JSON"},
      {"capture", "run a launch file with raw capture of every device stream"},
      {"replay-raw", "play a raw capture back into the services as the devices sent it"},
      {"sim", "the simulator"},
      {"report", "write a report"},
      {"gateway", "serve DDS topics to Foxglove / a browser over WebSocket"},
      {"record", "record every pitsense topic to an MCAP file (ros2 profile)"},
      {"replay", "publish an MCAP recording back onto DDS (original timing or --rate)"},
  };
  return k;
}

fs::path self_dir() {
  std::error_code ec;
  fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : p.parent_path();
}

bool is_executable(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0;
}

// Subcommands present beside this binary: every executable pitsense-<sub>.
std::vector<std::string> available(const fs::path& dir) {
  std::vector<std::string> subs;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    if (n.rfind("pitsense-", 0) == 0 && n.size() > 9 && is_executable(e.path())) subs.push_back(n.substr(9));
  }
  std::sort(subs.begin(), subs.end());
  return subs;
}

void list(std::ostream& os, const fs::path& dir) {
  os << "usage: pitsense <command> [args...]   (pitsense <command> --help for its options)\n\n"
        "commands in " << dir.string() << ":\n";
  const auto subs = available(dir);
  if (subs.empty()) os << "  (none)\n";
  for (const auto& s : subs) {
    auto it = known().find(s);
    os << "  " << s << std::string(s.size() < 10 ? 10 - s.size() : 1, ' ')
       << (it != known().end() ? it->second : "") << "\n";
  }
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  const fs::path dir = self_dir();
  if (argc < 2) {
    list(std::cout, dir);
    return 0;
  }
  const std::string sub = argv[1];
  if (sub == "--help" || sub == "-h" || sub == "help") {
    list(std::cout, dir);
    return 0;
  }
  const bool valid = !sub.empty() && sub[0] != '-' && sub.find('/') == std::string::npos;
  const fs::path target = dir / ("pitsense-" + sub);
  if (!valid || !is_executable(target)) {
    std::vector<std::string> names;
    for (const auto& [k, v] : known()) names.push_back(k);
    for (const auto& a : available(dir)) {
      if (!known().count(a)) names.push_back(a);
    }
    std::cerr << "pitsense: unknown command '" << sub << "'";
    if (valid && known().count(sub)) std::cerr << " (" << target.string() << " is not built)";
    std::cerr << "\nknown commands: " << joined(names) << "\n";
    return kExitUsage;
  }
  std::vector<char*> args;
  std::string arg0 = "pitsense-" + sub;
  args.push_back(arg0.data());
  for (int i = 2; i < argc; ++i) args.push_back(argv[i]);
  args.push_back(nullptr);
  ::execv(target.c_str(), args.data());
  std::cerr << "pitsense: cannot execute " << target.string() << ": " << std::strerror(errno) << "\n";
  return kExitExecFailed;
}
