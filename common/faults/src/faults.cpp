#include "auvsil/faults/faults.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <sstream>

namespace auvsil::faults {
namespace {

constexpr std::array<const char*, kKindCount> kNames = {
    "clear",      "dropout", "stuck",  "bias", "noise", "scale",   "max_range", "spurious",
    "rate_limit", "drift",   "freeze", "drop", "delay", "corrupt", "silent"};

constexpr std::array<const char*, 5> kSonars = {"vertical_altimeter", "forward_altimeter",
                                                "sss_port", "sss_starboard", "fls"};
constexpr std::array<const char*, 5> kActuators = {"fin_top", "fin_bottom", "fin_port",
                                                   "fin_starboard", "propeller"};
constexpr std::array<const char*, 4> kNav = {"nav", "nav_position", "nav_heading", "nav_depth"};
constexpr std::array<const char*, 5> kNavSensors = {"imu_gyro", "imu_accel", "dvl", "depth_sensor",
                                                    "heading_sensor"};

template <class A>
bool in(const A& names, const std::string& s) {
  return std::find_if(names.begin(), names.end(), [&](const char* n) { return s == n; }) !=
         names.end();
}

bool valid_name(const std::string& s) {
  return !s.empty() && s.size() <= 64 && std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-';
  });
}

uint64_t splitmix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// Kinds each target family accepts.
using Kinds = std::vector<Kind>;
const Kinds kSonarKinds = {Kind::kClear, Kind::kDropout, Kind::kStuck,    Kind::kBias,
                           Kind::kNoise, Kind::kScale,   Kind::kMaxRange, Kind::kSpurious};
const Kinds kFinKinds = {Kind::kClear, Kind::kDropout, Kind::kStuck,    Kind::kBias,
                         Kind::kNoise, Kind::kScale,   Kind::kRateLimit};
const Kinds kPropellerKinds = {Kind::kClear, Kind::kDropout, Kind::kStuck,
                               Kind::kBias,  Kind::kNoise,   Kind::kScale};
const Kinds kNavKinds = {Kind::kClear, Kind::kFreeze};
const Kinds kNavOffsetKinds = {Kind::kClear, Kind::kBias, Kind::kDrift};
const Kinds kImuKinds = {Kind::kClear, Kind::kBias, Kind::kNoise, Kind::kScale};
const Kinds kDvlKinds = {Kind::kClear, Kind::kDropout, Kind::kBias, Kind::kNoise, Kind::kScale};
const Kinds kDepthSensorKinds = {Kind::kClear, Kind::kDropout, Kind::kBias, Kind::kNoise,
                                 Kind::kStuck};
const Kinds kHeadingSensorKinds = {Kind::kClear, Kind::kDropout, Kind::kBias, Kind::kNoise};
const Kinds kChannelKinds = {Kind::kClear, Kind::kDrop, Kind::kDelay, Kind::kFreeze,
                             Kind::kCorrupt};
const Kinds kNodeKinds = {Kind::kClear, Kind::kSilent};

const Kinds* kinds_for(const std::string& target) {
  if (in(kSonars, target)) return &kSonarKinds;
  if (target == "propeller") return &kPropellerKinds;
  if (in(kActuators, target)) return &kFinKinds;
  if (target == "nav") return &kNavKinds;
  if (in(kNav, target)) return &kNavOffsetKinds;
  if (target == "imu_gyro" || target == "imu_accel") return &kImuKinds;
  if (target == "dvl") return &kDvlKinds;
  if (target == "depth_sensor") return &kDepthSensorKinds;
  if (target == "heading_sensor") return &kHeadingSensorKinds;
  std::string a, b;
  if (parse_channel_target(target, a, b)) return &kChannelKinds;
  if (parse_node_target(target, a)) return &kNodeKinds;
  return nullptr;
}

std::string join(const Kinds& ks) {
  std::string s;
  for (Kind k : ks) s += (s.empty() ? "" : ", ") + std::string(kind_name(k));
  return s;
}
}  // namespace

const char* kind_name(Kind kind) {
  const int i = static_cast<int>(kind);
  return i >= 0 && i < kKindCount ? kNames[static_cast<size_t>(i)] : "unknown";
}

bool kind_from_name(const std::string& name, Kind& kind) {
  for (int i = 0; i < kKindCount; ++i) {
    if (name == kNames[static_cast<size_t>(i)]) {
      kind = static_cast<Kind>(i);
      return true;
    }
  }
  return false;
}

bool parse_channel_target(const std::string& target, std::string& channel, std::string& node) {
  if (target.rfind("channel:", 0) != 0) return false;
  const std::string rest = target.substr(8);
  const size_t at = rest.find('@');
  channel = rest.substr(0, at);
  node = at == std::string::npos ? "" : rest.substr(at + 1);
  return valid_name(channel) && (at == std::string::npos || valid_name(node));
}

bool parse_node_target(const std::string& target, std::string& node) {
  if (target.rfind("node:", 0) != 0) return false;
  node = target.substr(5);
  return valid_name(node);
}

Owner owner_of(const std::string& target) {
  if (in(kSonars, target)) return Owner::kSonar;
  if (in(kActuators, target)) return Owner::kPlant;
  if (in(kNav, target)) return Owner::kGnc;
  if (in(kNavSensors, target)) return Owner::kNavSensors;
  std::string a, b;
  if (parse_channel_target(target, a, b) || parse_node_target(target, a)) return Owner::kRuntime;
  return Owner::kNone;
}

std::string check(const Fault& f) {
  const std::string who = "fault on '" + f.target + "' (" + kind_name(f.kind) + ")";
  const Kinds* ks = kinds_for(f.target);
  if (!ks) {
    return "fault target '" + f.target + "' is unknown; targets: " + describe_targets();
  }
  if (std::find(ks->begin(), ks->end(), f.kind) == ks->end()) {
    return "fault on '" + f.target + "': kind " + std::to_string(static_cast<int>(f.kind)) + " (" +
           kind_name(f.kind) + ") does not apply; kinds: " + join(*ks);
  }
  if (f.start_us < 0 || f.start_us > 10'000'000'000'000LL)
    return who + ": start time must be in [0, 1e7] s";
  if (!std::isfinite(f.duration_s) || f.duration_s < 0.0 || f.duration_s > 1e7)
    return who + ": duration_s must be in [0, 1e7] (0 = until cleared)";
  if (!std::isfinite(f.value) || !std::isfinite(f.value2))
    return who + ": value and value2 must be finite";
  const bool fls = f.target == "fls";
  if (f.beam_first != -1 || f.beam_last != -1) {
    if (!fls) return who + ": beam_first/beam_last apply to the fls only";
    if (f.kind == Kind::kClear) return who + ": a clear ends every fls fault and takes no beams";
    if (f.beam_first < 0 || f.beam_last > 44 || f.beam_first > f.beam_last)
      return who + ": beams must satisfy 0 <= beam_first <= beam_last <= 44";
  }
  auto range = [&](double lo, double hi, const char* unit) -> std::string {
    if (f.value < lo || f.value > hi) {
      std::ostringstream s;
      s << who << ": value " << f.value << " must be in [" << lo << ", " << hi << "] " << unit;
      return s.str();
    }
    return "";
  };
  const Owner o = owner_of(f.target);
  const bool propeller = f.target == "propeller";
  if (o == Owner::kNavSensors) {  // navigation sensors: units by target
    const bool gyro = f.target == "imu_gyro", accel = f.target == "imu_accel";
    const bool heading = f.target == "heading_sensor", depth = f.target == "depth_sensor";
    switch (f.kind) {
      case Kind::kBias:
        if (gyro) return range(-0.1, 0.1, "rad/s");
        if (accel) return range(-10.0, 10.0, "m/s^2");
        if (heading) return range(-std::numbers::pi, std::numbers::pi, "rad");
        return depth ? range(-1000.0, 1000.0, "m") : range(-10.0, 10.0, "m/s");
      case Kind::kNoise:
        if (gyro || heading)
          return range(0.0, 1.0, gyro ? "rad/s (standard deviation)" : "rad (standard deviation)");
        if (accel) return range(0.0, 10.0, "m/s^2 (standard deviation)");
        return depth ? range(0.0, 100.0, "m (standard deviation)")
                     : range(0.0, 10.0, "m/s (standard deviation)");
      case Kind::kScale:
        return range(0.0, 10.0, "(factor)");
      case Kind::kStuck:
        return range(-100.0, 10000.0, "m");
      default:
        return "";
    }
  }
  switch (f.kind) {
    case Kind::kStuck:
      if (o == Owner::kSonar) return range(0.0, 1000.0, "m");
      return propeller ? range(-100.0, 100.0, "rev/s")
                       : range(-0.5 * std::numbers::pi, 0.5 * std::numbers::pi, "rad");
    case Kind::kBias:
      if (o == Owner::kSonar) return range(-1000.0, 1000.0, "m");
      if (f.target == "nav_heading") return range(-std::numbers::pi, std::numbers::pi, "rad");
      if (o == Owner::kGnc) {
        if (std::fabs(f.value2) > 1e5) return who + ": value2 must be in [-1e5, 1e5] m";
        return range(-1e5, 1e5, "m");
      }
      return propeller ? range(-100.0, 100.0, "rev/s") : range(-1.0, 1.0, "rad");
    case Kind::kNoise:
      if (o == Owner::kSonar) return range(0.0, 100.0, "m (standard deviation)");
      return propeller ? range(0.0, 100.0, "rev/s (standard deviation)")
                       : range(0.0, 1.0, "rad (standard deviation)");
    case Kind::kScale:
      return range(0.0, 10.0, "(factor)");
    case Kind::kSpurious:
      return range(0.01, 1000.0, "m (ghost echo range)");
    case Kind::kRateLimit:
      return range(1e-4, 100.0, "rad/s");
    case Kind::kDrift:
      if (f.target == "nav_heading") return range(-1.0, 1.0, "rad/s");
      if (std::fabs(f.value2) > 100.0) return who + ": value2 must be in [-100, 100] m/s";
      return range(-100.0, 100.0, "m/s");
    case Kind::kDrop:
    case Kind::kCorrupt:
      return range(0.0, 1.0, "(fraction of messages)");
    case Kind::kDelay:
      if (f.value != std::round(f.value)) return who + ": value must be a whole number of ticks";
      return range(1.0, 1000.0, "ticks");
    default:
      return "";
  }
}

std::string describe_targets() {
  return "sonars (vertical_altimeter, forward_altimeter, sss_port, sss_starboard, fls "
         "[beam_first..beam_last]): " +
         join(kSonarKinds) +
         "; fins (fin_top, fin_bottom, fin_port, fin_starboard): " + join(kFinKinds) +
         "; propeller: " + join(kPropellerKinds) + "; nav: " + join(kNavKinds) +
         "; nav_position, nav_heading, nav_depth: " + join(kNavOffsetKinds) +
         "; imu_gyro, imu_accel: " + join(kImuKinds) + "; dvl: " + join(kDvlKinds) +
         "; depth_sensor: " + join(kDepthSensorKinds) +
         "; heading_sensor: " + join(kHeadingSensorKinds) +
         "; channel:NAME or channel:NAME@node: " + join(kChannelKinds) +
         "; node:NAME: " + join(kNodeKinds);
}

void Schedule::add(Fault f) {
  if (f.kind == Kind::kClear) {
    for (Fault& g : faults_)
      if (g.target == f.target && g.start_us <= f.start_us)
        g.end_us = std::min(g.end_us, f.start_us);
    return;
  }
  f.end_us = f.duration_s > 0.0
                 ? f.start_us + static_cast<int64_t>(std::llround(f.duration_s * 1e6))
                 : kForever;
  faults_.push_back(std::move(f));
}

std::vector<const Fault*> Schedule::active(const std::string& target, int64_t t_us) const {
  std::vector<const Fault*> out;
  for (const Fault& f : faults_)
    if (f.target == target && f.active_at(t_us)) out.push_back(&f);
  return out;
}

double uniform01(uint64_t seed, uint64_t a, uint64_t b) {
  const uint64_t h = splitmix(splitmix(splitmix(seed) ^ a) ^ b);
  return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);  // [0, 1)
}

double standard_normal(uint64_t seed, uint64_t a, uint64_t b) {
  // Box-Muller on two independent uniforms.
  const double u1 = 1.0 - uniform01(seed, a, b);  // (0, 1]
  const double u2 = uniform01(seed ^ 0x5bd1e995ULL, a, b);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

uint64_t hash_string(const std::string& s) {
  uint64_t h = 14695981039346656037ULL;  // FNV-1a offset basis
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ULL;
  return h;
}

}  // namespace auvsil::faults
