#include "pitsense/launch/launch_file.hpp"

#include <set>

#include "pitsense/config/config.hpp"

namespace pitsense::launch {
namespace {

// pitsense::config has no list-of-strings / map-of-strings readers, and Node::finish() only
// knows keys read through it, so maps with such keys check their keys here instead.
void check_keys(config::Node& n, const std::set<std::string>& allowed) {
  const YAML::Node raw = n.raw();
  if (!raw.IsMap()) return;
  for (const auto& kv : raw) {
    const std::string k = kv.first.as<std::string>();
    if (!allowed.count(k)) n.error(k, "unknown key");
  }
}

YAML::Node raw_value(const config::Node& n, const std::string& key) {
  const YAML::Node raw = n.raw();
  return raw[key];
}

std::vector<std::string> read_string_list(config::Node& n, const std::string& key) {
  std::vector<std::string> out;
  if (!n.has(key)) return out;
  const YAML::Node v = raw_value(n, key);
  if (!v.IsSequence()) {
    n.error(key, "expected a list of strings");
    return out;
  }
  for (size_t i = 0; i < v.size(); ++i) {
    if (!v[i].IsScalar()) {
      n.error(key + "[" + std::to_string(i) + "]", "expected a string");
      continue;
    }
    out.push_back(v[i].Scalar());
  }
  return out;
}

bool valid_env_name(const std::string& k) {
  if (k.empty() || (k[0] >= '0' && k[0] <= '9')) return false;
  for (char c : k) {
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
    if (!ok) return false;
  }
  return true;
}

std::map<std::string, std::string> read_env(config::Node& n, const std::string& key) {
  std::map<std::string, std::string> out;
  if (!n.has(key)) return out;
  const YAML::Node v = raw_value(n, key);
  if (!v.IsMap()) {
    n.error(key, "expected a map of NAME: value");
    return out;
  }
  for (const auto& kv : v) {
    const std::string k = kv.first.as<std::string>();
    if (!valid_env_name(k)) {
      n.error(key + "." + k, "not a valid environment variable name ([A-Za-z_][A-Za-z0-9_]*)");
      continue;
    }
    if (!kv.second.IsScalar()) {
      n.error(key + "." + k, "expected a string value");
      continue;
    }
    out[k] = kv.second.Scalar();
  }
  return out;
}

bool valid_process_name(const std::string& s) {
  if (s.empty() || s.size() > 64) return false;
  for (char c : s) {
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-' || c == '.';
    if (!ok) return false;
  }
  return s != "." && s != "..";
}

template <class T>
void optional_into(config::Node& n, const std::string& key, config::Range range, T* field) {
  if (auto v = n.get_optional<T>(key, range)) *field = *v;
}

ProcessSpec read_process(config::Node& p) {
  ProcessSpec s;  // its member initialisers are the defaults (stated once)
  s.name = p.get<std::string>("name");
  if (p.has("name") && !s.name.empty() && !valid_process_name(s.name)) {
    p.error("name", "'" + s.name + "' must be 1-64 characters of [A-Za-z0-9_.-]");
  }
  s.command = p.get<std::string>("command");
  if (p.has("command") && s.command.empty()) p.error("command", "must not be empty");
  s.args = read_string_list(p, "args");
  if (auto cfg = p.get_optional<std::string>("config")) {
    if (cfg->empty()) {
      p.error("config", "must not be empty");
    } else {
      s.args.push_back("--config");
      s.args.push_back(*cfg);
    }
  }
  s.env = read_env(p, "env");
  if (auto r = p.get_enum_optional("restart", {"never", "on-failure", "always"})) {
    (void)parse_restart_policy(*r, &s.restart.policy);
  }
  if (auto b = p.child_optional("restart_backoff_s")) {
    optional_into<double>(*b, "initial", {.min = 0, .max = 3600}, &s.restart.backoff.initial_s);
    optional_into<double>(*b, "max", {.min = 0, .max = 3600}, &s.restart.backoff.max_s);
    optional_into<double>(*b, "factor", {.min = 1, .max = 100}, &s.restart.backoff.factor);
    b->finish();
    if (s.restart.backoff.max_s < s.restart.backoff.initial_s) {
      b->error("max", "must be >= initial");
    }
  }
  optional_into<int>(p, "max_restarts", {.min = -1, .max = 1e6}, &s.restart.max_restarts);
  optional_into<double>(p, "stable_after_s", {.min = 0, .max = 1e6}, &s.restart.stable_after_s);
  optional_into<double>(p, "stop_timeout_s", {.min = 0.01, .max = 3600}, &s.stop_timeout_s);
  optional_into<double>(p, "ready_delay_s", {.min = 0, .max = 3600}, &s.ready_delay_s);
  check_keys(p, {"name", "command", "args", "config", "env", "restart", "restart_backoff_s",
                 "max_restarts", "stable_after_s", "stop_timeout_s", "ready_delay_s"});
  return s;
}

Result<LaunchFile> parse_document(config::Document doc) {
  LaunchFile lf;
  lf.file = doc.file;
  config::Reader r(std::move(doc));
  auto root = r.root();
  lf.env = read_env(root, "env");
  std::map<std::string, std::string> seen;  // name -> key path of its first use
  auto procs = root.children("processes");
  if (root.has("processes") && root.raw()["processes"].IsSequence() &&
      root.raw()["processes"].size() == 0) {
    root.error("processes", "must list at least one process");
  }
  for (auto& p : procs) {
    ProcessSpec s = read_process(p);
    if (!s.name.empty()) {
      auto [it, inserted] = seen.emplace(s.name, p.path());
      if (!inserted) p.error("name", "duplicate name '" + s.name + "' (first used at " + it->second + ")");
    }
    lf.processes.push_back(std::move(s));
  }
  check_keys(root, {"env", "processes"});
  if (!r.ok()) return r.as_error();
  return lf;
}

}  // namespace

Result<LaunchFile> parse_launch_file(const std::string& yaml_text, const std::string& name) {
  auto doc = config::load_string(yaml_text, name);
  if (!doc) return doc.error();
  return parse_document(std::move(doc.value()));
}

Result<LaunchFile> load_launch_file(const std::string& path) {
  auto doc = config::load_file(path);
  if (!doc) return doc.error();
  return parse_document(std::move(doc.value()));
}

std::map<std::string, std::string> merged_env(const LaunchFile& lf, const ProcessSpec& spec) {
  std::map<std::string, std::string> env = lf.env;
  for (const auto& [k, v] : spec.env) env[k] = v;
  return env;
}

}  // namespace pitsense::launch
