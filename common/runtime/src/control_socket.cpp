#include "auvsil/runtime/control_socket.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <regex>

#include "auvsil/runtime/errors.hpp"

namespace auvsil::runtime {

namespace {
constexpr uint32_t kShortMagic = 0x4c433032;  // "LC02", LCM's unfragmented UDP message
}

ControlSocket::ControlSocket(const std::string& url) : buf_(65536) {
  static const std::regex kUdpm(R"(udpm://([0-9.]+):(\d+).*)");
  std::smatch m;
  if (!std::regex_match(url, m, kUdpm)) throw ConfigError("control bus '" + url + "': not udpm");
  fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd_ < 0) throw ConfigError("control bus: socket(): " + std::string(std::strerror(errno)));
  int one = 1;
  ::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
#ifdef SO_REUSEPORT
  ::setsockopt(fd_, SOL_SOCKET, SO_REUSEPORT, &one, sizeof one);
#endif
  int rcvbuf = 4 << 20;
  ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_ANY);
  addr.sin_port = htons(static_cast<uint16_t>(std::stoi(m[2])));
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) {
    const std::string err = std::strerror(errno);
    ::close(fd_);
    throw ConfigError("control bus '" + url + "': bind: " + err);
  }
  ip_mreq mreq{};
  if (::inet_pton(AF_INET, m[1].str().c_str(), &mreq.imr_multiaddr) != 1) {
    ::close(fd_);
    throw ConfigError("control bus '" + url + "': bad group address");
  }
  mreq.imr_interface.s_addr = htonl(INADDR_ANY);
  if (::setsockopt(fd_, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mreq, sizeof mreq) < 0) {
    const std::string err = std::strerror(errno);
    ::close(fd_);
    throw ConfigError("control bus '" + url + "': join group: " + err);
  }
  ::fcntl(fd_, F_SETFL, ::fcntl(fd_, F_GETFL) | O_NONBLOCK);
}

ControlSocket::~ControlSocket() {
  if (fd_ >= 0) ::close(fd_);
}

bool ControlSocket::read(std::string& channel, std::vector<uint8_t>& payload) {
  for (;;) {
    const ssize_t n = ::recv(fd_, buf_.data(), buf_.size(), 0);
    if (n < 0) return false;  // EAGAIN: nothing pending
    if (n < 9) continue;
    uint32_t magic = 0;
    std::memcpy(&magic, buf_.data(), 4);
    if (ntohl(magic) != kShortMagic) continue;
    const auto* begin = buf_.data() + 8;
    const auto* end = buf_.data() + n;
    const auto* nul = static_cast<const uint8_t*>(std::memchr(begin, 0, end - begin));
    if (!nul) continue;
    channel.assign(reinterpret_cast<const char*>(begin), nul - begin);
    payload.assign(nul + 1, end);
    return true;
  }
}

}  // namespace auvsil::runtime
