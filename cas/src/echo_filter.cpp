#include "auvsil/cas/echo_filter.hpp"

#include <algorithm>
#include <cmath>

namespace auvsil::cas {

namespace {
// Channel c of a frame: 0-3 the altimeters and side-scans, 4 + i FLS beam i.
RawRange& channel(SonarFrame& f, int c) {
  switch (c) {
    case 0:
      return f.vertical_altimeter;
    case 1:
      return f.forward_altimeter;
    case 2:
      return f.sss_port;
    case 3:
      return f.sss_starboard;
    default:
      return f.fls[static_cast<size_t>(c - 4)];
  }
}

bool is_echo(const RawRange& r, double max_range_m) {
  return r.status == static_cast<int8_t>(Status::kValid) && std::isfinite(r.range_m) &&
         r.range_m >= 0.0 && r.range_m < max_range_m;
}

bool is_invalid(const RawRange& r) {
  return (r.status != static_cast<int8_t>(Status::kValid) &&
          r.status != static_cast<int8_t>(Status::kNoEcho)) ||
         !std::isfinite(r.range_m);
}
}  // namespace

bool EchoFilter::confirmed(int c, double range_m) const {
  const double tol = p_.tolerance_m + p_.tolerance_fraction * range_m;
  // The same sonar; an FLS beam also its neighbours (the fan moves between pings).
  const int lo = c < 4 ? c : std::max(4, c - 1), hi = c < 4 ? c : std::min(kChannels - 1, c + 1);
  int hits = 1;
  for (int k = 0; k < frames_; ++k) {
    for (int n = lo; n <= hi; ++n) {
      const Return& h = history_[static_cast<size_t>(k)][static_cast<size_t>(n)];
      if (h.echo && std::abs(h.range_m - range_m) <= tol) {
        ++hits;
        break;
      }
    }
  }
  return hits >= p_.hits;
}

SonarFrame EchoFilter::filter(const SonarFrame& raw) {
  if (p_.window <= 1) return raw;
  if (last_utime_us_ == raw.utime_us) return last_result_;
  const double max_range = std::isfinite(raw.max_range_m) && raw.max_range_m > 0.0
                               ? raw.max_range_m
                               : 0.0;  // a broken frame: nothing counts as an echo
  SonarFrame out = raw;
  Returns now{}, confirmed_now{};
  for (int c = 0; c < kChannels; ++c) {
    const RawRange& r = channel(out, c);
    now[static_cast<size_t>(c)] = {is_echo(r, max_range), r.range_m};
  }
  for (int c = 0; c < kChannels; ++c) {
    const auto i = static_cast<size_t>(c);
    RawRange& r = channel(out, c);
    if (now[i].echo) {
      held_[i] = 0;
      if (confirmed(c, now[i].range_m)) {
        confirmed_now[i] = now[i];
      } else {
        r.status = static_cast<int8_t>(Status::kInvalid);
        ++counts_.unconfirmed;
      }
    } else if (is_invalid(r) && last_out_[i].echo && held_[i] < p_.hold_frames) {
      r = {last_out_[i].range_m, static_cast<int8_t>(Status::kValid)};
      confirmed_now[i] = last_out_[i];
      ++held_[i];
      ++counts_.held;
    } else {
      held_[i] = 0;
    }
  }
  for (int k = std::min(frames_, kMaxWindow - 1); k > 0; --k)
    history_[static_cast<size_t>(k)] = history_[static_cast<size_t>(k - 1)];
  history_[0] = now;
  frames_ = std::min(frames_ + 1, std::min(p_.window - 1, kMaxWindow));
  last_out_ = confirmed_now;
  last_utime_us_ = raw.utime_us;
  last_result_ = out;
  return out;
}

}  // namespace auvsil::cas
