// pitsense-capture --out DIR [--log-dir DIR] [LAUNCH_FILE]
// Runs the pipeline of a launch file (default deploy/launch/pipeline.yaml) under `pitsense launch`
// with PITSENSE_CAPTURE_DIR=DIR, so that pitsense-timesync and pitsense-pose record every raw
// byte they exchange with the devices into DIR (docs/capture.md) while the pipeline runs as
// usual. `pitsense replay-raw DIR` plays it back. Exit codes are pitsense launch's.
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  std::string out, launch_file = "deploy/launch/pipeline.yaml";
  std::vector<std::string> pass;
  bool file_given = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if ((a == "--out" || a == "--log-dir") && i + 1 < argc) {
      if (a == "--out") {
        out = argv[++i];
      } else {
        pass.push_back(a);
        pass.push_back(argv[++i]);
      }
    } else if (a == "-h" || a == "--help") {
      std::cout << "usage: pitsense capture --out DIR [--log-dir DIR] [LAUNCH_FILE]\n"
                   "  runs LAUNCH_FILE (default deploy/launch/pipeline.yaml) with raw capture into DIR\n";
      return 0;
    } else if (!a.empty() && a[0] != '-' && !file_given) {
      launch_file = a;
      file_given = true;
    } else {
      std::cerr << "pitsense-capture: unknown argument '" << a
                << "'\nusage: pitsense capture --out DIR [--log-dir DIR] [LAUNCH_FILE]\n";
      return 2;
    }
  }
  if (out.empty()) {
    std::cerr << "pitsense-capture: --out DIR is required\n";
    return 2;
  }
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) {
    std::cerr << "pitsense-capture: cannot create " << out << ": " << ec.message() << "\n";
    return 2;
  }
  setenv("PITSENSE_CAPTURE_DIR", std::filesystem::absolute(out).c_str(), 1);
  char self[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  const std::string dir = n > 0 ? std::filesystem::path(std::string(self, static_cast<size_t>(n))).parent_path().string() : ".";
  const std::string launch = dir + "/pitsense-launch";
  std::vector<std::string> args = {launch};
  args.insert(args.end(), pass.begin(), pass.end());
  args.push_back(launch_file);
  std::vector<char*> cargs;
  for (auto& a : args) cargs.push_back(a.data());
  cargs.push_back(nullptr);
  std::cout << "pitsense-capture: raw capture into " << out << std::endl;
  execv(launch.c_str(), cargs.data());
  std::cerr << "pitsense-capture: cannot run " << launch << ": " << std::strerror(errno) << "\n";
  return 127;
}
