#include "auvsil/config/yaml.hpp"

#include <algorithm>
#include <sstream>

namespace auvsil::config {

namespace {
std::string fmt_range(double min, double max) {
  std::ostringstream s;
  s << "[" << min << ", " << max << "]";
  return s.str();
}
}  // namespace

Node Node::load_file(const std::string& file) {
  runtime::require_readable_file(file, "YAML file");
  try {
    return Node(YAML::LoadFile(file), file);
  } catch (const YAML::BadFile&) {
    throw ConfigError(file + ": cannot open file");
  } catch (const YAML::Exception& e) {
    throw ConfigError(file + ": line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  } catch (const std::exception& e) {  // e.g. a read error of the stream
    throw ConfigError(file + ": cannot be read as YAML: " + e.what());
  }
}

std::string Node::where(const std::string& key) const {
  return file_ + ": key " + (path_.empty() ? key : path_ + "." + key);
}

bool Node::has(const std::string& key) const {
  return node_.IsMap() && node_[key].IsDefined() && !node_[key].IsNull();
}

YAML::Node Node::get(const std::string& key) const {
  if (!node_.IsMap())
    throw ConfigError(file_ + ": " + (path_.empty() ? "top level" : path_) + " must be a map");
  YAML::Node n = node_[key];
  if (!n.IsDefined() || n.IsNull()) throw ConfigError(where(key) + ": missing");
  return n;
}

Node Node::child(const std::string& key) const {
  YAML::Node n = get(key);
  if (!n.IsMap()) throw ConfigError(where(key) + ": must be a map");
  return Node(n, file_, path_.empty() ? key : path_ + "." + key);
}

std::optional<Node> Node::maybe_child(const std::string& key) const {
  if (!has(key)) return std::nullopt;
  return child(key);
}

std::vector<Node> Node::sequence(const std::string& key) const {
  YAML::Node n = get(key);
  if (!n.IsSequence()) throw ConfigError(where(key) + ": must be a list");
  std::vector<Node> out;
  for (size_t i = 0; i < n.size(); ++i) {
    out.emplace_back(n[i], file_,
                     (path_.empty() ? key : path_ + "." + key) + "[" + std::to_string(i) + "]");
  }
  return out;
}

std::vector<std::string> Node::keys() const {
  std::vector<std::string> out;
  if (!node_.IsMap()) return out;
  for (const auto& kv : node_) {
    if (!kv.first.IsScalar())
      throw ConfigError(file_ + ": " + (path_.empty() ? "top level" : "key " + path_) +
                        ": a key must be a plain word, not a list or map");
    out.push_back(kv.first.as<std::string>());
  }
  return out;
}

double Node::number(const std::string& key, double min, double max) const {
  YAML::Node n = get(key);
  double v = 0.0;
  try {
    if (!n.IsScalar()) throw YAML::Exception(n.Mark(), "not a number");
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    throw ConfigError(where(key) + ": must be a number in " + fmt_range(min, max));
  }
  if (!std::isfinite(v) || v < min || v > max) {
    std::ostringstream s;
    s << where(key) << ": " << v << " is outside the allowed range " << fmt_range(min, max);
    throw ConfigError(s.str());
  }
  return v;
}

double Node::number_or(const std::string& key, double fallback, double min, double max) const {
  return has(key) ? number(key, min, max) : fallback;
}

int64_t Node::integer(const std::string& key, int64_t min, int64_t max) const {
  YAML::Node n = get(key);
  int64_t v = 0;
  try {
    if (!n.IsScalar()) throw YAML::Exception(n.Mark(), "not an integer");
    v = n.as<int64_t>();
  } catch (const YAML::Exception&) {
    throw ConfigError(where(key) + ": must be an integer in [" + std::to_string(min) + ", " +
                      std::to_string(max) + "]");
  }
  if (v < min || v > max) {
    throw ConfigError(where(key) + ": " + std::to_string(v) + " is outside the allowed range [" +
                      std::to_string(min) + ", " + std::to_string(max) + "]");
  }
  return v;
}

int64_t Node::integer_or(const std::string& key, int64_t fallback, int64_t min, int64_t max) const {
  return has(key) ? integer(key, min, max) : fallback;
}

bool Node::boolean(const std::string& key) const {
  YAML::Node n = get(key);
  try {
    if (!n.IsScalar()) throw YAML::Exception(n.Mark(), "not a boolean");
    return n.as<bool>();
  } catch (const YAML::Exception&) {
    throw ConfigError(where(key) + ": must be true or false");
  }
}

bool Node::boolean_or(const std::string& key, bool fallback) const {
  return has(key) ? boolean(key) : fallback;
}

std::string Node::text(const std::string& key) const {
  YAML::Node n = get(key);
  if (!n.IsScalar()) throw ConfigError(where(key) + ": must be a string");
  return n.as<std::string>();
}

std::string Node::text_or(const std::string& key, const std::string& fallback) const {
  return has(key) ? text(key) : fallback;
}

std::string Node::choice(const std::string& key, const std::vector<std::string>& allowed) const {
  const std::string v = text(key);
  if (std::find(allowed.begin(), allowed.end(), v) == allowed.end()) {
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : " | ") + a;
    throw ConfigError(where(key) + ": '" + v + "' is not one of " + list);
  }
  return v;
}

std::string Node::choice_or(const std::string& key, const std::string& fallback,
                            const std::vector<std::string>& allowed) const {
  return has(key) ? choice(key, allowed) : fallback;
}

std::vector<double> Node::numbers(const std::string& key, size_t count, double min,
                                  double max) const {
  YAML::Node n = get(key);
  if (!n.IsSequence() || n.size() != count) {
    throw ConfigError(where(key) + ": must be a list of " + std::to_string(count) + " numbers");
  }
  std::vector<double> out;
  for (size_t i = 0; i < count; ++i) {
    double v = 0.0;
    try {
      v = n[i].as<double>();
    } catch (const YAML::Exception&) {
      throw ConfigError(where(key) + "[" + std::to_string(i) + "]: must be a number");
    }
    if (!std::isfinite(v) || v < min || v > max) {
      std::ostringstream s;
      s << where(key) << "[" << i << "]: " << v << " is outside the allowed range "
        << fmt_range(min, max);
      throw ConfigError(s.str());
    }
    out.push_back(v);
  }
  return out;
}

void Node::only_keys(const std::vector<std::string>& allowed) const {
  for (const auto& k : keys()) {
    if (std::find(allowed.begin(), allowed.end(), k) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw ConfigError(where(k) + ": unknown key (allowed: " + list + ")");
    }
  }
}

YAML::Node merge_yaml(const YAML::Node& base, const YAML::Node& over) {
  if (!over || over.IsNull()) return YAML::Clone(base);
  if (!base || !base.IsMap() || !over.IsMap()) return YAML::Clone(over);
  YAML::Node out = YAML::Clone(base);
  for (const auto& kv : over) {
    const std::string key = kv.first.as<std::string>();
    out[key] = merge_yaml(base[key], kv.second);
  }
  return out;
}

}  // namespace auvsil::config
