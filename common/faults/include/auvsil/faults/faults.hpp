// Injected faults (docs/faults.md): what a fault names, who applies it, whether
// its values make sense, and which faults are active at a simulated time.
// Pure: the nodes convert fault_t messages into Fault and apply the active ones
// to what they own (sonar: the five sonars; plant: fins and propeller; gnc:
// navigation; navsensors: IMU, DVL, depth and heading sensors; the node runtime: channels
// and nodes).
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace auvsil::faults {

// = fault_t KIND_*
enum class Kind : int8_t {
  kClear = 0,
  kDropout = 1,    // sonar: invalid; fin: holds where it is; propeller: lost (0 rev/s)
  kStuck = 2,      // value [m, rad or rev/s]
  kBias = 3,       // value added [m, rad, rev/s]; nav_position: value north, value2 east [m]
  kNoise = 4,      // Gaussian, standard deviation value [m, rad, rev/s]
  kScale = 5,      // times value [-]
  kMaxRange = 6,   // sonar sees nothing (no echo within max range)
  kSpurious = 7,   // sonar: a ghost echo at range value [m] where the true echo is farther
  kRateLimit = 8,  // fin: slew at most value [rad/s]
  kDrift = 9,      // nav_*: offset growing at value (value2) per second [m/s or rad/s]
  kFreeze = 10,    // nav: estimate frozen; channel: the receiver keeps the last message
  kDrop = 11,      // channel: drop a fraction value [0, 1] of the messages
  kDelay = 12,     // channel: deliver value [ticks] late
  kCorrupt = 13,   // channel: a fraction value [0, 1] of the messages get every float NaN
  kSilent = 14,    // node: keeps acknowledging ticks, publishes nothing
};
inline constexpr int kKindCount = 15;

// Who applies a fault.
enum class Owner { kNone, kSonar, kPlant, kGnc, kNavSensors, kRuntime };

inline constexpr int64_t kForever = std::numeric_limits<int64_t>::max();

struct Fault {
  int64_t start_us = 0;
  std::string target;
  Kind kind = Kind::kClear;
  double value = 0.0;
  double value2 = 0.0;
  double duration_s = 0.0;  // 0 = until cleared
  int beam_first = -1;      // fls only; -1 = every beam
  int beam_last = -1;
  uint64_t seed = 1;
  int64_t end_us = kForever;  // set by Schedule::add (start + duration, or a later clear)

  bool active_at(int64_t t_us) const { return t_us >= start_us && t_us < end_us; }
  // fls beam b is affected (always true for other targets).
  bool covers_beam(int b) const { return beam_first < 0 || (b >= beam_first && b <= beam_last); }
};

const char* kind_name(Kind kind);
// "dropout" -> kDropout; false when unknown.
bool kind_from_name(const std::string& name, Kind& kind);

Owner owner_of(const std::string& target);
// For "channel:NAME" and "channel:NAME@node": NAME and the receiving node ("" = every receiver).
// False for any other target.
bool parse_channel_target(const std::string& target, std::string& channel, std::string& node);
// For "node:NAME": NAME. False for any other target.
bool parse_node_target(const std::string& target, std::string& node);

// "" when the fault is applicable; otherwise a message naming the target, kind or value
// that is wrong and what is allowed.
std::string check(const Fault& fault);

// One line per target family: targets, kinds and value meaning (--list-targets, docs).
std::string describe_targets();

// The faults a node has been told about, and which are active when.
class Schedule {
 public:
  // Adds a checked fault. A kClear ends every earlier fault on the same target at its start.
  void add(Fault fault);
  // Faults on `target` active at t_us, oldest first.
  std::vector<const Fault*> active(const std::string& target, int64_t t_us) const;
  const std::vector<Fault>& all() const { return faults_; }
  bool empty() const { return faults_.empty(); }

 private:
  std::vector<Fault> faults_;
};

// Deterministic draws keyed by (seed, a, b): the same keys give the same number in every
// process and run (splitmix64).
double uniform01(uint64_t seed, uint64_t a, uint64_t b);
double standard_normal(uint64_t seed, uint64_t a, uint64_t b);
uint64_t hash_string(const std::string& s);

}  // namespace auvsil::faults
