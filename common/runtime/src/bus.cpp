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

std::string control_url(const std::string& url) {
  if (url.rfind("udpm://", 0) != 0) return url;
  check_bus_url(url);
  static const std::regex kPort(R"((udpm://[0-9.]+:)(\d+)(.*))");
  std::smatch m;
  std::regex_match(url, m, kPort);
  const int port = std::stoi(m[2]);
  return m[1].str() + std::to_string(port == 65535 ? port - 1 : port + 1) + m[3].str();
}

std::string random_bus_url() {
  std::random_device rd;
  std::uniform_int_distribution<int> group(1, 254), port(10000, 32767);
  // even ports: port + 1 is the control bus
  return "udpm://239.255.76." + std::to_string(group(rd)) + ":" + std::to_string(2 * port(rd)) +
         "?ttl=0";
}

}  // namespace auvsil::runtime
