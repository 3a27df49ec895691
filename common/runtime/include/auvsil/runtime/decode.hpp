// Decoding LCM messages from untrusted bytes. The lcm-gen C++ decoders resize arrays and
// strings to the length the message claims before checking it against the buffer, so a
// negative or absurd length throws (std::length_error, std::bad_alloc) from inside the
// LCM callback. Every message the runtime takes goes through safe_decode instead.
#pragma once

#include <exception>

#include <lcm/lcm-cpp.hpp>

namespace auvsil::runtime {

// True when data[0, size) is exactly one message of type T (right fingerprint, every length
// consistent); false, never an exception, otherwise.
template <class T>
bool safe_decode(const void* data, int size, T& out) {
  if (data == nullptr || size < 8) return false;
  try {
    return out.decode(data, 0, size) == size;
  } catch (const std::exception&) {
    return false;
  }
}

template <class T>
bool safe_decode(const lcm::ReceiveBuffer* rbuf, T& out) {
  return safe_decode(rbuf->data, static_cast<int>(rbuf->data_size), out);
}

}  // namespace auvsil::runtime
