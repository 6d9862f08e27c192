// OVERVIEW
// The launch-file model: which processes to start, in which order, with which arguments,
// environment and restart rules. Parsing is strict (pitsense::config): every problem is
// reported as "file:key: reason", unknown keys included. Nothing here touches the file
// system beyond reading the YAML text; resolving commands to executables and checking that
// referenced files exist is the supervisor's job (services/launch).
//
//   auto lf = pitsense::launch::load_launch_file("deploy/launch/pipeline.yaml");
//   if (!lf) { std::cerr << lf.error().message << "\n"; return 2; }
//   for (const ProcessSpec& p : lf->processes) ...   // start order; stop in reverse
#pragma once

#include <map>
#include <string>
#include <vector>

#include "pitsense/core/result.hpp"
#include "pitsense/launch/restart.hpp"

namespace pitsense::launch {

/// One supervised process. Also what a program (e.g. `pitsense demo`) passes to
/// Supervisor::start() directly, without a launch file.
struct ProcessSpec {
  std::string name;     // [A-Za-z0-9_.-]+, unique; prefixes its log lines as "[name] "
  std::string command;  // executable: absolute, relative with a '/', or a bare name
  std::vector<std::string> args;            // argv[1..]
  std::map<std::string, std::string> env;   // added to (and overriding) the inherited env
  RestartRules restart;
  double stop_timeout_s = 5.0;  // [s] SIGTERM, then SIGKILL after this long
  double ready_delay_s = 0.0;   // [s] wait after starting this one before the next
};

struct LaunchFile {
  std::string file;                         // path as given
  std::map<std::string, std::string> env;   // applied to every process (process env wins)
  std::vector<ProcessSpec> processes;       // start order; stopped in reverse
};

/// Parses launch-file YAML text; `name` is the file name used in error messages.
/// Error code "config", message: every problem, one "file:key: reason" per line.
Result<LaunchFile> parse_launch_file(const std::string& yaml_text, const std::string& name);
/// Reads and parses a launch file.
Result<LaunchFile> load_launch_file(const std::string& path);

/// The process environment for `spec` under `lf`: global env, then the process's own.
std::map<std::string, std::string> merged_env(const LaunchFile& lf, const ProcessSpec& spec);

}  // namespace pitsense::launch
