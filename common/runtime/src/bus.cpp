#include "auvsil/runtime/bus.hpp"

#include <random>
#include <regex>

#include "auvsil/runtime/errors.hpp"

namespace auvsil::runtime {

void check_bus_url(const std::string& url) {
  if (url.rfind("memq://", 0) == 0) return;
  if (url.rfind("udpm://", 0) != 0) {
    throw ConfigError("bus URL '" + url + "': only udpm:// (ttl=0) and memq:// are allowed");
  }
  static const std::regex kUdpm(R"(udpm://(\d+)\.(\d+)\.(\d+)\.(\d+):(\d+)(\?(.*))?)");
  std::smatch m;
  if (!std::regex_match(url, m, kUdpm)) {
    throw ConfigError("bus URL '" + url + "': expected udpm://A.B.C.D:PORT?ttl=0");
  }
  const int first = std::stoi(m[1]);
  if (first < 224 || first > 239) {
    throw ConfigError("bus URL '" + url + "': " + m[1].str() + ".x.x.x is not a multicast group");
  }
  const int port = std::stoi(m[5]);
  if (port < 1 || port > 65535) throw ConfigError("bus URL '" + url + "': bad port");
  const std::string query = m[7];
  static const std::regex kTtl(R"((^|&)ttl=(\d+))");
  std::smatch t;
  if (!std::regex_search(query, t, kTtl)) {
    throw ConfigError("bus URL '" + url + "': give ttl=0 explicitly (traffic stays on the host)");
  }
  if (std::stoi(t[2]) != 0) {
    throw ConfigError("bus URL '" + url + "': ttl > 0 is refused (traffic must stay on the host)");
  }
}

std::string random_bus_url() {
  std::random_device rd;
  std::uniform_int_distribution<int> group(1, 254), port(20000, 60000);
  return "udpm://239.255.76." + std::to_string(group(rd)) + ":" + std::to_string(port(rd)) +
         "?ttl=0";
}

}  // namespace auvsil::runtime
