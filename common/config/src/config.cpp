#include "pitsense/config/config.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <type_traits>

namespace pitsense::config {

Result<Document> load_string(const std::string& text, const std::string& name) {
  try {
    YAML::Node root = YAML::Load(text);
    if (!root || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
    if (!root.IsMap()) return make_error("config", name + ": top level must be a map", name);
    return Document{name, root};
  } catch (const YAML::Exception& e) {
    return make_error("config",
                      name + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax: " + e.msg,
                      name);
  }
}

Result<Document> load_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error("config", path + ": cannot open file", path);
  std::stringstream ss;
  ss << in.rdbuf();
  return load_string(ss.str(), path);
}

Reader::Reader(Document doc) : doc_(std::move(doc)) {}

Node Reader::root() { return Node(this, doc_.root, ""); }

void Reader::add_error(const std::string& key_path, const std::string& reason) {
  errors_.push_back(doc_.file + ":" + (key_path.empty() ? "<root>" : key_path) + ": " + reason);
}

Error Reader::as_error() const {
  std::string all;
  for (const auto& e : errors_) {
    if (!all.empty()) all += "\n";
    all += e;
  }
  return make_error("config", all, doc_.file);
}

Node::Node(Reader* reader, YAML::Node node, std::string path)
    : reader_(reader), node_(std::move(node)), path_(std::move(path)) {}

std::string Node::key_path(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

void Node::error(const std::string& key, const std::string& reason) {
  reader_->add_error(key.empty() ? path_ : key_path(key), reason);
}

bool Node::has(const std::string& key) const {
  if (!node_.IsMap()) return false;
  const YAML::Node& cn = node_;  // const access never inserts the key
  const YAML::Node n = cn[key];
  return n.IsDefined() && !n.IsNull();
}

std::optional<YAML::Node> Node::lookup(const std::string& key, bool required) {
  used_.insert(key);
  if (!has(key)) {
    if (required) error(key, "missing required key");
    return std::nullopt;
  }
  const YAML::Node& cn = node_;
  return cn[key];
}

template <class T>
std::optional<T> Node::convert(const YAML::Node& n, const std::string& key, Range range) {
  if constexpr (std::is_same_v<T, std::string>) {
    if (!n.IsScalar()) {
      error(key, "expected a string");
      return std::nullopt;
    }
    return n.Scalar();
  } else if constexpr (std::is_same_v<T, bool>) {
    bool v = false;
    if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v)) {
      error(key, "expected true or false, got '" + (n.IsScalar() ? n.Scalar() : "<non-scalar>") + "'");
      return std::nullopt;
    }
    return v;
  } else {
    T v{};
    if (!n.IsScalar() || !YAML::convert<T>::decode(n, v)) {
      error(key, std::string("expected ") + (std::is_integral_v<T> ? "an integer" : "a number") +
                     ", got '" + (n.IsScalar() ? n.Scalar() : "<non-scalar>") + "'");
      return std::nullopt;
    }
    const double d = static_cast<double>(v);
    if (std::isnan(d) || d < range.min || d > range.max) {
      std::ostringstream os;
      os << "value " << n.Scalar() << " out of range [" << range.min << ", " << range.max << "]";
      error(key, os.str());
      return std::nullopt;
    }
    return v;
  }
}

template <class T>
T Node::get(const std::string& key, Range range, T fallback) {
  auto n = lookup(key, true);
  if (!n) return fallback;
  return convert<T>(*n, key, range).value_or(fallback);
}

template <class T>
std::optional<T> Node::get_optional(const std::string& key, Range range) {
  auto n = lookup(key, false);
  if (!n) return std::nullopt;
  return convert<T>(*n, key, range);
}

std::optional<std::vector<double>> Node::get_vector_optional(const std::string& key, size_t size,
                                                             Range range) {
  auto found = lookup(key, false);
  if (!found) return std::nullopt;
  const YAML::Node n = *found;
  if (!n.IsSequence() || (size != 0 && n.size() != size)) {
    error(key, "expected a list of " + std::to_string(size) + " numbers");
    return std::nullopt;
  }
  std::vector<double> out;
  for (size_t i = 0; i < n.size(); ++i) {
    auto v = convert<double>(n[i], key + "[" + std::to_string(i) + "]", range);
    if (!v) return std::nullopt;
    out.push_back(*v);
  }
  return out;
}

std::vector<double> Node::get_vector(const std::string& key, size_t size, Range range) {
  if (!has(key)) {
    lookup(key, true);
    return std::vector<double>(size, 0.0);
  }
  return get_vector_optional(key, size, range).value_or(std::vector<double>(size, 0.0));
}

std::optional<std::string> Node::get_enum_optional(const std::string& key,
                                                   const std::vector<std::string>& allowed) {
  auto v = get_optional<std::string>(key);
  if (!v) return std::nullopt;
  for (const auto& a : allowed) {
    if (*v == a) return v;
  }
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  error(key, "'" + *v + "' is not one of: " + list);
  return std::nullopt;
}

std::string Node::get_enum(const std::string& key, const std::vector<std::string>& allowed) {
  if (!has(key)) {
    lookup(key, true);
    return allowed.empty() ? std::string() : allowed.front();
  }
  return get_enum_optional(key, allowed).value_or(allowed.empty() ? std::string() : allowed.front());
}

std::vector<std::string> Node::get_string_list(const std::string& key) {
  std::vector<std::string> out;
  const auto found = lookup(key, true);
  if (!found) return out;
  const YAML::Node n = *found;
  const auto add = [&](const std::string& item) {
    const auto b = item.find_first_not_of(" \t"), e = item.find_last_not_of(" \t");
    if (b != std::string::npos) out.push_back(item.substr(b, e - b + 1));
  };
  if (n.IsScalar()) {
    const std::string& text = n.Scalar();
    size_t from = 0;
    while (from <= text.size()) {  // one step per item: bounded by the text's length
      const size_t to = std::min(text.find(',', from), text.size());
      add(text.substr(from, to - from));
      from = to + 1;
    }
    return out;
  }
  if (!n.IsSequence()) {
    error(key, "expected a list of strings");
    return out;
  }
  for (size_t i = 0; i < n.size(); ++i) {
    if (!n[i].IsScalar()) {
      reader_->add_error(key_path(key) + "[" + std::to_string(i) + "]", "expected a string");
      continue;
    }
    add(n[i].Scalar());
  }
  return out;
}

Node Node::child(const std::string& key) {
  auto n = lookup(key, true);
  if (n && !n->IsMap()) error(key, "expected a map");
  return Node(reader_, n && n->IsMap() ? *n : YAML::Node(YAML::NodeType::Map), key_path(key));
}

std::optional<Node> Node::child_optional(const std::string& key) {
  auto n = lookup(key, false);
  if (!n) return std::nullopt;
  if (!n->IsMap()) {
    error(key, "expected a map");
    return std::nullopt;
  }
  return Node(reader_, *n, key_path(key));
}

std::vector<Node> Node::children(const std::string& key) {
  auto found = lookup(key, true);
  std::vector<Node> out;
  if (!found) return out;
  const YAML::Node n = *found;
  if (!n.IsSequence()) {
    error(key, "expected a list");
    return out;
  }
  for (size_t i = 0; i < n.size(); ++i) {
    const std::string p = key_path(key) + "[" + std::to_string(i) + "]";
    if (!n[i].IsMap()) {
      reader_->add_error(p, "expected a map");
      continue;
    }
    out.emplace_back(reader_, n[i], p);
  }
  return out;
}

void Node::finish() {
  if (!node_.IsMap()) return;
  for (const auto& kv : node_) {
    const std::string k = kv.first.as<std::string>();
    if (!used_.count(k)) error(k, "unknown key");
  }
}

template int Node::get<int>(const std::string&, Range, int);
template unsigned Node::get<unsigned>(const std::string&, Range, unsigned);
template int64_t Node::get<int64_t>(const std::string&, Range, int64_t);
template uint64_t Node::get<uint64_t>(const std::string&, Range, uint64_t);
template double Node::get<double>(const std::string&, Range, double);
template bool Node::get<bool>(const std::string&, Range, bool);
template std::string Node::get<std::string>(const std::string&, Range, std::string);
template std::optional<int> Node::get_optional<int>(const std::string&, Range);
template std::optional<unsigned> Node::get_optional<unsigned>(const std::string&, Range);
template std::optional<int64_t> Node::get_optional<int64_t>(const std::string&, Range);
template std::optional<uint64_t> Node::get_optional<uint64_t>(const std::string&, Range);
template std::optional<double> Node::get_optional<double>(const std::string&, Range);
template std::optional<bool> Node::get_optional<bool>(const std::string&, Range);
template std::optional<std::string> Node::get_optional<std::string>(const std::string&, Range);

std::string key_table_markdown(const std::string& section, std::span<const KeySpec> keys,
                               const YAML::Node& shipped_section) {
  std::string t = "| key | unit | default | range | meaning |\n|---|---|---|---|---|\n";
  for (const KeySpec& k : keys) {
    const YAML::Node& cn = shipped_section;  // const access never inserts the key
    const YAML::Node v = cn.IsMap() ? cn[std::string(k.name)] : YAML::Node();
    const std::string shipped = v.IsDefined() && v.IsScalar() ? v.Scalar() : "(missing)";
    t += "| `" + section + "." + std::string(k.name) + "` | " + std::string(k.unit) + " | " +
         shipped + " | " + range_text(k) + " | " + std::string(k.meaning) + " |\n";
  }
  return t;
}

}  // namespace pitsense::config
