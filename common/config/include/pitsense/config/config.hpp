// OVERVIEW
// Strict YAML configuration reading. A ConfigReader walks a YAML tree, reads typed values
// with range checks, and collects *every* problem as "file:key.path: reason" (unknown keys
// included) instead of stopping at the first. Defaults live in deploy/config/*.yaml; code
// passes no second copy of them except where a key is documented as optional.
//
//   auto doc = pitsense::config::load_file("deploy/config/pose.yaml");   // Result<Document>
//   pitsense::config::Reader r(doc.value());
//   auto n = r.root();
//   double rate = n.get<double>("rate_hz", {.min = 1, .max = 1000});
//   auto origin = n.child("origin");
//   double lat = origin.get<double>("lat_deg", {.min = -90, .max = 90});
//   std::string mode = n.get_enum("mode", {"udp", "tcp", "serial"});
//   std::optional<int> port = n.get_optional<int>("port");
//   n.finish();     // unknown keys in this map become errors
//   if (!r.ok()) { for (auto& e : r.errors()) std::cerr << e << "\n"; return 2; }
#pragma once

#include <yaml-cpp/yaml.h>

#include <limits>
#include <memory>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <vector>

#include "pitsense/core/keys.hpp"
#include "pitsense/core/result.hpp"

namespace pitsense::config {

struct Document {
  std::string file;  // path as given (used in error messages)
  YAML::Node root;
};

/// Loads and parses a YAML file; errors name the file (and line for syntax errors).
Result<Document> load_file(const std::string& path);
/// Parses YAML text; `name` is used as the file name in messages.
Result<Document> load_string(const std::string& text, const std::string& name);

struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
};

class Reader;

/// A view on one YAML map (or sequence element) at a key path.
class Node {
 public:
  Node(Reader* reader, YAML::Node node, std::string path);

  template <class T>
  T get(const std::string& key, Range range = {}, T fallback = T{});
  template <class T>
  std::optional<T> get_optional(const std::string& key, Range range = {});
  /// A fixed-size list of numbers, e.g. center_m: [x, y].
  std::vector<double> get_vector(const std::string& key, size_t size, Range range = {});
  std::optional<std::vector<double>> get_vector_optional(const std::string& key, size_t size,
                                                         Range range = {});
  std::string get_enum(const std::string& key, const std::vector<std::string>& allowed);
  /// The same through a key table entry (pitsense/core/keys.hpp): its range, its choices.
  template <class T>
  T get(const KeySpec& k) {
    return get<T>(std::string(k.name), Range{k.min, k.max});
  }
  std::string get_enum(const KeySpec& k) { return get_enum(std::string(k.name), choices(k)); }
  std::optional<std::string> get_enum_optional(const std::string& key,
                                               const std::vector<std::string>& allowed);
  /// A required list of strings: a YAML sequence (`[a, b]` or one `- a` per line), or one
  /// comma-separated string (`a, b`); items trimmed, empty items skipped. A non-string element
  /// is an error naming its index (key[i]).
  std::vector<std::string> get_string_list(const std::string& key);
  bool has(const std::string& key) const;
  Node child(const std::string& key);            // required map
  std::optional<Node> child_optional(const std::string& key);
  std::vector<Node> children(const std::string& key);  // required sequence of maps
  /// Records an error at this node's path (or path.key).
  void error(const std::string& key, const std::string& reason);
  /// Keys present in the map but never read become "unknown key" errors.
  void finish();
  const std::string& path() const { return path_; }
  YAML::Node raw() const { return node_; }

 private:
  std::optional<YAML::Node> lookup(const std::string& key, bool required);
  std::string key_path(const std::string& key) const;
  template <class T>
  std::optional<T> convert(const YAML::Node& n, const std::string& key, Range range);

  Reader* reader_;
  YAML::Node node_;
  std::string path_;
  std::set<std::string> used_;
};

class Reader {
 public:
  explicit Reader(Document doc);
  Node root();
  [[nodiscard]] bool ok() const { return errors_.empty(); }
  /// Each "file:key.path: reason".
  const std::vector<std::string>& errors() const { return errors_; }
  void add_error(const std::string& key_path, const std::string& reason);
  const std::string& file() const { return doc_.file; }
  /// All errors joined by newlines, as one Error (code "config").
  Error as_error() const;

 private:
  Document doc_;
  std::vector<std::string> errors_;
};

/// The README parameter table of one config section, from its key table (pitsense/core/keys.hpp)
/// and the shipped file's values of that section (the defaults: every key there is required):
///   | key | unit | default | range | meaning |
/// one row per key, in table order, the key written `section.name`. Tests compare it with the
/// README's block between "<!-- keys: section -->" and "<!-- /keys -->".
std::string key_table_markdown(const std::string& section, std::span<const KeySpec> keys,
                               const YAML::Node& shipped_section);

}  // namespace pitsense::config
