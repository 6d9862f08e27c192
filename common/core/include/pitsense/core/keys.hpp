// OVERVIEW
// Key tables: each config section's keys stated once, beside the core that uses them — name,
// unit, accepted range (or choices) and meaning. The service's config reader reads through the
// table (config::Node::get(spec), get_enum(spec)), the core checks its own limits with the same
// numbers, and a unit test renders the README parameter table from it (the default column from
// the shipped deploy/config file, where every key is required), so the README cannot drift.
// A core reports a bad field as a FieldError at its YAML key path; the reader adds the file
// name ("file:key: reason").
//
//   inline constexpr KeySpec kKeys[] = {{"lagrange_n", "samples", 1, 8, true, "", "window size"}};
//   int n = node.get<int>(key_spec(kKeys, "lagrange_n"));
#pragma once

#include <cmath>
#include <cstdlib>
#include <span>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

namespace pitsense {

struct KeySpec {
  std::string_view name;     ///< key within its section, e.g. "lagrange_n"
  std::string_view unit;     ///< "m", "s", "samples"; "—" when none
  double min = 0, max = 0;   ///< accepted range of a number (choices empty)
  bool integer = false;      ///< an integer key (the range is printed as "a..b")
  std::string_view choices;  ///< an enum key: "a|b|c" (min/max unused)
  std::string_view meaning;  ///< one line, for the README table
};

/// A rejected field: its YAML key path within the file ("interpolation.lagrange_n") and why.
struct FieldError {
  std::string key;
  std::string reason;
};

/// The spec named `name` in `table`; a missing name is a programming error (aborts).
inline const KeySpec& key_spec(std::span<const KeySpec> table, std::string_view name) {
  for (const KeySpec& k : table) {
    if (k.name == name) return k;
  }
  std::abort();  // the tests read every key of every table
}

/// Like printf's %g: 0.001, 2, 1e+06.
inline std::string number_text(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

/// "1..8" (integer), "0.001..2" (number, number_text), "nearest, linear" (choices).
inline std::string range_text(const KeySpec& k) {
  if (!k.choices.empty()) {
    std::string s(k.choices);
    for (size_t i = 0; (i = s.find('|', i)) != std::string::npos;) s.replace(i, 1, ", ");
    return s;
  }
  if (k.integer) return std::to_string(std::llround(k.min)) + ".." + std::to_string(std::llround(k.max));
  return number_text(k.min) + ".." + number_text(k.max);
}

/// The choices of an enum key, in table order.
inline std::vector<std::string> choices(const KeySpec& k) {
  std::vector<std::string> out;
  std::string_view c = k.choices;
  while (!c.empty()) {
    const size_t bar = c.find('|');
    out.emplace_back(c.substr(0, bar));
    c = bar == std::string_view::npos ? std::string_view{} : c.substr(bar + 1);
  }
  return out;
}

/// "key: reason" lines, for an Error message.
inline std::string to_lines(const std::vector<FieldError>& errors) {
  std::string s;
  for (const auto& e : errors) s += (s.empty() ? "" : "\n") + e.key + ": " + e.reason;
  return s;
}

}  // namespace pitsense
