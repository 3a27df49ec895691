// A thread-free receiver for the lockstep control bus (SIM_JOIN, SIM_ACK) of
// the clock master. It reads LCM's own UDP multicast packets ("LC02" short
// messages) straight from a socket the master selects on, which saves liblcm's
// receive-thread hand-off per acknowledgement on the master's critical path.
// Participants still publish with liblcm; only the master's receive is raw.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace auvsil::runtime {

class ControlSocket {
 public:
  // url: udpm://GROUP:PORT?ttl=0 (throws ConfigError if it cannot be joined).
  explicit ControlSocket(const std::string& url);
  ~ControlSocket();
  ControlSocket(const ControlSocket&) = delete;
  ControlSocket& operator=(const ControlSocket&) = delete;

  int fd() const { return fd_; }
  // Reads one pending packet without blocking; false when none is pending.
  // Fragmented (large) LCM messages are skipped: control messages are small.
  bool read(std::string& channel, std::vector<uint8_t>& payload);

 private:
  int fd_ = -1;
  std::vector<uint8_t> buf_;
};

}  // namespace auvsil::runtime
