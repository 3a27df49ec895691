// Command-line parsing shared by every auvsil binary: "--key value" pairs and
// bare "--flag"s into a map; unknown keys are refused with the usage text.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace auvsil::runtime {

struct OptionSpec {
  std::string key;         // without dashes
  std::string value_name;  // "" for a flag
  std::string help;
};

// Parses argv[1..]. Throws ConfigError for a stray word, an unknown key, a
// missing value or a repeated key.
std::map<std::string, std::string> parse_args(int argc, char** argv,
                                              const std::vector<OptionSpec>& allowed);

// Checked conversions of option values; throw ConfigError naming the option.
double arg_number(const std::map<std::string, std::string>& args, const std::string& key,
                  double fallback, double min, double max);
std::string arg_text(const std::map<std::string, std::string>& args, const std::string& key,
                     const std::string& fallback);
bool arg_flag(const std::map<std::string, std::string>& args, const std::string& key);

std::string usage_text(const std::string& program, const std::string& synopsis,
                       const std::string& description, const std::vector<OptionSpec>& options);

// The field documentation of an LCM type (its .lcm file), "" if unknown.
std::string lcm_type_doc(const std::string& type);

}  // namespace auvsil::runtime
