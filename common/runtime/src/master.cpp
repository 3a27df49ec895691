#include <algorithm>
#include <cstdio>
#include <sstream>

#include "auvsil/runtime/lockstep.hpp"

namespace auvsil::runtime {

namespace {
double seconds(WallClock::duration d) {
  return std::chrono::duration<double>(d).count();
}

std::string json_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      out += ' ';
    } else {
      out += c;
    }
  }
  return out;
}
}  // namespace

std::string RunSummary::to_json() const {
  std::ostringstream s;
  s << "{\"status\": \"" << status << "\", \"reason\": \"" << json_escape(reason)
    << "\", \"ended_by\": \"" << json_escape(ended_by) << "\", \"ticks\": " << ticks
    << ", \"sim_time_s\": " << sim_time_s << ", \"wall_time_s\": " << wall_time_s
    << ", \"late_acks\": " << late_acks << "}";
  return s.str();
}

ClockMaster::ClockMaster(lcm::LCM& bus, lcm::LCM* control, MasterOptions options)
    : lcm_(bus), control_(control), options_(std::move(options)) {
  if (options_.tick_period_us <= 0) throw ConfigError("tick period must be positive");
  if (options_.participants.empty()) throw ConfigError("the clock master needs participants");
  if (options_.realtime && options_.speed <= 0.0) options_.speed = 1.0;
  if (control_) {
    // Raw subscriptions decoded by safe_decode: damaged control messages are dropped.
    for (const char* ch : {kJoinChannel, kAckChannel}) {
      subs_.push_back(control_->subscribeFunction(
          ch,
          +[](const lcm::ReceiveBuffer* rbuf, const std::string& channel, ClockMaster* m) {
            m->on_control_message(channel, rbuf->data, static_cast<int>(rbuf->data_size));
          },
          this));
    }
  }
  created_ = WallClock::now();
}

ClockMaster::~ClockMaster() {
  for (auto* s : subs_) control_->unsubscribe(s);
}

void ClockMaster::on_control_message(const std::string& channel, const void* data, int size) {
  bool ok = true;
  if (channel == kAckChannel) {
    tick_ack_t m;
    ok = safe_decode(data, size, m);
    if (ok) on_ack(nullptr, channel, &m);
  } else if (channel == kJoinChannel) {
    node_join_t m;
    ok = safe_decode(data, size, m);
    if (ok) on_join(nullptr, channel, &m);
  }
  if (!ok && damaged_[channel]++ == 0)
    std::fprintf(stderr, "[clock] damaged %s message dropped (%d bytes that are not a whole %s)\n",
                 channel.c_str(), size, channel == kAckChannel ? "tick_ack_t" : "node_join_t");
}

void ClockMaster::on_join(const lcm::ReceiveBuffer*, const std::string&, const node_join_t* msg) {
  if (started_ || done_) return;
  const auto& names = options_.participants;
  if (std::find(names.begin(), names.end(), msg->node) == names.end()) {
    if (!period_ticks_.count("?" + msg->node)) {
      std::fprintf(stderr, "[clock] ignoring unexpected participant '%s'\n", msg->node.c_str());
      period_ticks_["?" + msg->node] = 0;
    }
    return;
  }
  try {
    period_ticks_[msg->node] = period_ticks(msg->rate_hz, options_.tick_period_us, msg->node);
  } catch (const std::exception& e) {
    stop(e.what(), msg->node, true);
  }
}

void ClockMaster::on_ack(const lcm::ReceiveBuffer*, const std::string&, const tick_ack_t* msg) {
  if (done_) return;
  if (msg->status == tick_ack_t::STATUS_ERROR) {
    stop("node '" + msg->node + "' failed: " + msg->reason, msg->node, true);
    return;
  }
  if (msg->status == tick_ack_t::STATUS_END_RUN && !end_after_tick_) {
    end_after_tick_ = true;
    end_reason_ = msg->reason;
    end_by_ = msg->node;
  }
  last_ack_[msg->node] = WallClock::now();
  if (msg->tick == tick_) waiting_.erase(msg->node);
}

bool ClockMaster::tick_complete() const {
  return waiting_.empty();
}

void ClockMaster::publish_tick(WallClock::time_point now) {
  ++tick_;
  waiting_.clear();
  for (const auto& name : options_.participants) {
    if (tick_ % period_ticks_.at(name) == 0) waiting_.insert(name);
  }
  sim_clock_t c;
  c.tick = tick_;
  c.utime = tick_ * options_.tick_period_us;
  c.tick_period_us = options_.tick_period_us;
  c.mode = options_.realtime ? sim_clock_t::MODE_REALTIME : sim_clock_t::MODE_LOCKSTEP;
  c.command = sim_clock_t::COMMAND_TICK;
  lcm_.publish(kClockChannel, &c);
  tick_sent_ = now;
  summary_.ticks = tick_ + 1;
  if (tick_sink) tick_sink(c);
}

void ClockMaster::stop(const std::string& reason, const std::string& by, bool failed) {
  if (done_) return;
  done_ = true;
  sim_clock_t c;
  c.tick = std::max<int64_t>(tick_, 0);
  c.utime = c.tick * options_.tick_period_us;
  c.tick_period_us = options_.tick_period_us;
  c.mode = options_.realtime ? sim_clock_t::MODE_REALTIME : sim_clock_t::MODE_LOCKSTEP;
  c.command = sim_clock_t::COMMAND_STOP;
  c.reason = reason;
  lcm_.publish(kClockChannel, &c);
  if (tick_sink) tick_sink(c);
  const auto now = WallClock::now();
  summary_.status = failed ? "failed" : "ended";
  summary_.reason = reason;
  summary_.ended_by = by;
  summary_.sim_time_s = 1e-6 * static_cast<double>(c.utime);
  summary_.wall_time_s = seconds(now - (started_ ? start_ : created_));
  for (const auto& [ch, n] : damaged_)
    std::fprintf(stderr, "[clock] %s: %llu damaged message%s dropped\n", ch.c_str(),
                 static_cast<unsigned long long>(n), n == 1 ? "" : "s");
}

void ClockMaster::poll(WallClock::time_point now) {
  if (done_) return;
  if (!started_) {
    std::vector<std::string> missing;
    for (const auto& n : options_.participants) {
      if (!period_ticks_.count(n)) missing.push_back(n);
    }
    if (missing.empty()) {
      started_ = true;
      start_ = now;
      publish_tick(now);
    } else if (seconds(now - created_) > options_.join_timeout_s) {
      std::string list;
      for (const auto& m : missing) list += (list.empty() ? "" : ", ") + m;
      stop("join timeout: no SIM_JOIN from " + list + " within " +
               std::to_string(options_.join_timeout_s) + " s",
           missing.front(), true);
    }
    return;
  }
  const double next_t_s = 1e-6 * static_cast<double>((tick_ + 1) * options_.tick_period_us);
  const bool paced = options_.speed > 0.0;
  const bool next_due = !paced || seconds(now - start_) >= next_t_s / options_.speed;
  if (options_.realtime) {
    if (!next_due) return;
    summary_.late_acks += static_cast<int64_t>(waiting_.size());
    for (const auto& n : options_.participants) {
      auto it = last_ack_.find(n);
      const auto since = it == last_ack_.end() ? start_ : it->second;
      if (seconds(now - since) > options_.ack_timeout_s) {
        stop("timeout: no acknowledgement from " + n + " within " +
                 std::to_string(options_.ack_timeout_s) + " s",
             n, true);
        return;
      }
    }
  } else if (!tick_complete()) {
    if (seconds(now - tick_sent_) > options_.ack_timeout_s) {
      std::string list;
      for (const auto& w : waiting_) list += (list.empty() ? "" : ", ") + w;
      stop("timeout: no acknowledgement of tick " + std::to_string(tick_) + " from " + list +
               " within " + std::to_string(options_.ack_timeout_s) + " s",
           *waiting_.begin(), true);
    }
    return;
  }
  if (end_after_tick_) {
    stop(end_reason_, end_by_, false);
    return;
  }
  if (next_t_s > options_.max_time_s + 1e-9) {
    stop("max_time_s reached", "", false);
    return;
  }
  if (!next_due) return;
  // Realtime: the next tick goes out on time even if some acks are late (counted above).
  publish_tick(now);
}

int ClockMaster::wait_ms(WallClock::time_point now) const {
  if (done_) return 0;
  if (!started_) return 20;
  if (options_.speed > 0.0) {
    const double next_t_s = 1e-6 * static_cast<double>((tick_ + 1) * options_.tick_period_us);
    const double due_in = next_t_s / options_.speed - seconds(now - start_);
    if (due_in <= 0.0) return 0;
    return std::min(50, static_cast<int>(due_in * 1000.0));
  }
  return 50;
}

}  // namespace auvsil::runtime
