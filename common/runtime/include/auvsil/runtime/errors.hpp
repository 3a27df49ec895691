#pragma once

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace auvsil::runtime {

// A bad configuration, scenario, terrain file or command-line value. The
// message names the file, the key and the allowed range.
struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Throws ConfigError "<path>: <what> ..." unless path is a regular file that can be opened
// for reading (a missing file, a directory, a device or an unreadable file are refused
// before any parser sees them).
inline void require_readable_file(const std::string& path, const std::string& what) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw ConfigError(path + ": " + what + " does not exist");
  if (fs::is_directory(st)) throw ConfigError(path + ": " + what + " is a directory, not a file");
  if (!fs::is_regular_file(st)) throw ConfigError(path + ": " + what + " is not a regular file");
  std::ifstream probe(path);
  if (!probe) {
    throw ConfigError(path + ": " + what + " cannot be read: " + std::strerror(errno));
  }
}

}  // namespace auvsil::runtime
