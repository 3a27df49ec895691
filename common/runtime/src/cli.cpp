#include "auvsil/runtime/cli.hpp"

#include <cmath>
#include <sstream>

#include "auvsil/runtime/errors.hpp"

namespace auvsil::runtime {

std::map<std::string, std::string> parse_args(int argc, char** argv,
                                              const std::vector<OptionSpec>& allowed) {
  std::map<std::string, std::string> out;
  for (int i = 1; i < argc; ++i) {
    std::string word = argv[i];
    if (word.rfind("--", 0) != 0 || word.size() < 3) {
      throw ConfigError("unexpected argument '" + word + "'");
    }
    std::string key = word.substr(2), value;
    bool inline_value = false;
    if (auto eq = key.find('='); eq != std::string::npos) {
      value = key.substr(eq + 1);
      key = key.substr(0, eq);
      inline_value = true;
    }
    const OptionSpec* spec = nullptr;
    for (const auto& a : allowed) {
      if (a.key == key) spec = &a;
    }
    if (!spec) throw ConfigError("unknown option --" + key);
    if (out.count(key)) throw ConfigError("option --" + key + " given twice");
    if (spec->value_name.empty()) {
      if (inline_value) throw ConfigError("option --" + key + " takes no value");
      out[key] = "true";
    } else if (inline_value) {
      out[key] = value;
    } else {
      if (i + 1 >= argc)
        throw ConfigError("option --" + key + " needs a value " + spec->value_name);
      out[key] = argv[++i];
    }
  }
  return out;
}

double arg_number(const std::map<std::string, std::string>& args, const std::string& key,
                  double fallback, double min, double max) {
  auto it = args.find(key);
  if (it == args.end()) return fallback;
  double v = 0.0;
  size_t used = 0;
  try {
    v = std::stod(it->second, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != it->second.size() || !std::isfinite(v) || v < min || v > max) {
    std::ostringstream s;
    s << "option --" << key << " '" << it->second << "': must be a number in [" << min << ", "
      << max << "]";
    throw ConfigError(s.str());
  }
  return v;
}

std::string arg_text(const std::map<std::string, std::string>& args, const std::string& key,
                     const std::string& fallback) {
  auto it = args.find(key);
  return it == args.end() ? fallback : it->second;
}

bool arg_flag(const std::map<std::string, std::string>& args, const std::string& key) {
  auto it = args.find(key);
  return it != args.end() && it->second == "true";
}

std::string usage_text(const std::string& program, const std::string& synopsis,
                       const std::string& description, const std::vector<OptionSpec>& options) {
  std::ostringstream s;
  s << "usage: " << program << " " << synopsis << "\n\n" << description << "\n\noptions:\n";
  for (const auto& o : options) {
    std::string left = "--" + o.key + (o.value_name.empty() ? "" : " " + o.value_name);
    s << "  " << left;
    for (size_t n = left.size(); n < 26; ++n) s << ' ';
    s << " " << o.help << "\n";
  }
  return s.str();
}

}  // namespace auvsil::runtime
