// Ping-to-ping echo confirmation (not in the thesis, which assumes noise-free sonar; a real
// altimeter, side-scan or FLS delivers ghosts, dropouts and range noise).
//
// Before validation, each return of a SONAR_RANGES frame is checked against the previous
// frames:
//   - an echo counts only when at least `hits` of the last `window` frames (this one
//     included) hold an echo on the same sonar (FLS: the same or an adjacent beam) within
//     tolerance_m + tolerance_fraction * range of it. An unconfirmed echo is passed on as
//     STATUS_INVALID: a single ghost never starts a manoeuvre, and an echo that is really
//     there is confirmed one frame later (the cost: 0.1 s of reaction at 10 Hz, 0.2 m at
//     2 m/s);
//   - a dropout (STATUS_INVALID) right after a confirmed echo is filled with that echo's
//     range for at most `hold_frames` frames (0.1 s at 10 Hz: the vehicle moves 0.2 m), so
//     one lost return does not break an FLS face or an ice run.
// window = 1 switches the filter off (the thesis's behaviour). A repeated frame (same
// utime) gives the same result. Pure: no clock, no bus.
#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include "auvsil/cas/types.hpp"

namespace auvsil::cas {

struct EchoFilterParams {
  int window = 1;                    // frames compared (1 = off)
  int hits = 2;                      // frames of the window that must hold the echo
  double tolerance_m = 1.0;          // constant part of the match tolerance
  double tolerance_fraction = 0.03;  // part proportional to range
  int hold_frames = 1;               // dropouts filled after a confirmed echo
};

struct EchoFilterCounts {
  int64_t unconfirmed = 0;  // echoes passed on as invalid
  int64_t held = 0;         // dropouts filled
};

class EchoFilter {
 public:
  static constexpr int kChannels = 4 + kFlsBeams;  // altimeters, side-scans, FLS beams
  static constexpr int kMaxWindow = 10;

  explicit EchoFilter(EchoFilterParams p = {}) : p_(p) {}
  SonarFrame filter(const SonarFrame& raw);
  const EchoFilterCounts& counts() const { return counts_; }

 private:
  struct Return {
    bool echo = false;
    double range_m = 0.0;
  };
  using Returns = std::array<Return, kChannels>;
  bool confirmed(int channel, double range_m) const;

  EchoFilterParams p_;
  std::array<Returns, kMaxWindow> history_{};  // raw echoes of the previous frames, newest first
  int frames_ = 0;                             // previous frames held in history_
  Returns last_out_{};                         // confirmed echoes of the previous frame
  std::array<int, kChannels> held_{};          // consecutive dropouts filled per channel
  int64_t last_utime_us_ = -1;                 // the frame last filtered (-1: none yet) ...
  SonarFrame last_result_{};                   // ... and its result
  EchoFilterCounts counts_;
};

}  // namespace auvsil::cas
