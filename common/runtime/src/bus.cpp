#include "auvsil/runtime/bus.hpp"

#include <algorithm>
#include <cstdio>
#include <random>
#include <regex>

#include "auvsil/runtime/errors.hpp"

namespace auvsil::runtime {

int check_bus_url(const std::string& url, bool allow_ttl) {
  if (url.rfind("memq://", 0) == 0) return 0;
  if (url.rfind("udpm://", 0) != 0) {
    throw ConfigError("bus URL '" + url + "': only udpm:// (ttl=0) and memq:// are allowed");
  }
  static const std::regex kUdpm(
      R"(udpm://(\d{1,3})\.(\d{1,3})\.(\d{1,3})\.(\d{1,3}):(\d{1,5})(\?(.*))?)");
  std::smatch m;
  if (!std::regex_match(url, m, kUdpm)) {
    throw ConfigError("bus URL '" + url + "': expected udpm://A.B.C.D:PORT?ttl=0");
  }
  const int first = std::stoi(m[1]);
  if (first < 224 || first > 239) {
    throw ConfigError("bus URL '" + url + "': " + m[1].str() + ".x.x.x is not a multicast group");
  }
  for (int i = 2; i <= 4; ++i)
    if (std::stoi(m[i]) > 255) throw ConfigError("bus URL '" + url + "': bad group address");
  const int port = std::stoi(m[5]);
  if (port < 1 || port > 65535) throw ConfigError("bus URL '" + url + "': bad port");
  const std::string query = m[7];
  static const std::regex kTtl(R"((^|&)ttl=([^&]*))");
  auto it = std::sregex_iterator(query.begin(), query.end(), kTtl);
  if (it == std::sregex_iterator()) {
    throw ConfigError("bus URL '" + url + "': give ttl=0 explicitly (traffic stays on the host)");
  }
  int ttl = 0;
  for (; it != std::sregex_iterator(); ++it) {  // every ttl= counts (liblcm takes the last)
    const std::string v = (*it)[2];
    if (v.empty() || v.size() > 3 || v.find_first_not_of("0123456789") != std::string::npos ||
        std::stoi(v) > 255)
      throw ConfigError("bus URL '" + url + "': ttl must be a whole number in [0, 255]");
    ttl = std::max(ttl, std::stoi(v));
  }
  if (ttl != 0 && !allow_ttl) {
    throw ConfigError("bus URL '" + url +
                      "': ttl > 0 is refused (traffic must stay on the host; --allow-ttl "
                      "overrides)");
  }
  return ttl;
}

int accept_bus_url(const std::string& program, const std::string& url, bool allow_ttl) {
  const int ttl = check_bus_url(url, allow_ttl);
  if (ttl > 0) {
    std::fprintf(stderr,
                 "%s: warning: bus URL '%s' has ttl=%d (--allow-ttl): LCM traffic leaves this "
                 "host, and anyone on the network can read the run and publish into it (LCM has "
                 "no authentication)\n",
                 program.c_str(), url.c_str(), ttl);
  }
  return ttl;
}

std::string control_url(const std::string& url) {
  if (url.rfind("udpm://", 0) != 0) return url;
  check_bus_url(url, true);  // the caller has refused or accepted its ttl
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
