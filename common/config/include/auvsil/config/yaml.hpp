// Checked YAML getters: every bad value stops the program with a message that
// names the file, the key and the allowed range (docs/design.md "Config").
#pragma once

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "auvsil/runtime/errors.hpp"

namespace auvsil::config {

using runtime::ConfigError;

// A YAML map plus where it came from, for error messages ("file.yaml: key a.b.c").
class Node {
 public:
  Node(YAML::Node node, std::string file, std::string path = "")
      : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)) {}

  // Parses a file; throws ConfigError (with the parser's line) on syntax errors.
  static Node load_file(const std::string& file);

  bool has(const std::string& key) const;
  Node child(const std::string& key) const;  // required map/sequence
  std::optional<Node> maybe_child(const std::string& key) const;
  std::vector<Node> sequence(const std::string& key) const;  // required sequence
  std::vector<std::string> keys() const;

  // Numbers: finite and inside [min, max].
  double number(const std::string& key, double min, double max) const;
  double number_or(const std::string& key, double fallback, double min, double max) const;
  int64_t integer(const std::string& key, int64_t min, int64_t max) const;
  int64_t integer_or(const std::string& key, int64_t fallback, int64_t min, int64_t max) const;
  bool boolean(const std::string& key) const;
  bool boolean_or(const std::string& key, bool fallback) const;
  std::string text(const std::string& key) const;
  std::string text_or(const std::string& key, const std::string& fallback) const;
  // One of the allowed words.
  std::string choice(const std::string& key, const std::vector<std::string>& allowed) const;
  std::string choice_or(const std::string& key, const std::string& fallback,
                        const std::vector<std::string>& allowed) const;
  // A fixed-length list of finite numbers inside [min, max].
  std::vector<double> numbers(const std::string& key, size_t count, double min, double max) const;

  // Refuses keys that are not in the allowed list (catches typos such as "critcal_distance_m").
  void only_keys(const std::vector<std::string>& allowed) const;

  const YAML::Node& yaml() const { return node_; }
  const std::string& file() const { return file_; }
  std::string where(const std::string& key) const;  // "file: key a.b"
  bool is_map() const { return node_.IsMap(); }

 private:
  YAML::Node get(const std::string& key) const;  // throws when missing
  YAML::Node node_;
  std::string file_;
  std::string path_;
};

// `over` laid on `base`, map by map (a scenario's override block on a config file's tree);
// anything but a map in `over` replaces what `base` has there.
YAML::Node merge_yaml(const YAML::Node& base, const YAML::Node& over);

}  // namespace auvsil::config
