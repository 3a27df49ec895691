#include <sys/select.h>
#include <unistd.h>

#include <algorithm>

#include <cstdio>
#include <sstream>

#include "auvsil/runtime/fault_replayer.hpp"
#include "auvsil/runtime/lockstep.hpp"

namespace auvsil::runtime {

namespace {
double seconds(WallClock::duration d) {
  return std::chrono::duration<double>(d).count();
}
}  // namespace

int handle_either(lcm::LCM& bus, lcm::LCM& control, int timeout_ms) {
  if (&bus == &control) return bus.handleTimeout(timeout_ms) > 0 ? 1 : 0;
  const int fa = bus.getFileno(), fb = control.getFileno();
  fd_set fds;
  FD_ZERO(&fds);
  FD_SET(fa, &fds);
  FD_SET(fb, &fds);
  timeval tv{timeout_ms / 1000, (timeout_ms % 1000) * 1000};
  if (select(std::max(fa, fb) + 1, &fds, nullptr, nullptr, &tv) <= 0) return 0;
  if (FD_ISSET(fa, &fds)) return bus.handle() == 0 ? 1 : 0;
  return control.handle() == 0 ? 1 : 0;
}

NodeDriver::NodeDriver(NodeBase& node, lcm::LCM& bus, lcm::LCM& control, DriverOptions options)
    : node_(node), lcm_(bus), control_(control), options_(options) {
  if (!options_.control_sink) {
    subs_.push_back(lcm_.subscribeFunction(
        kClockChannel,
        +[](const lcm::ReceiveBuffer* rbuf, const std::string& ch, NodeDriver* d) {
          sim_clock_t m;
          if (safe_decode(rbuf, m))
            d->on_clock(rbuf, ch, &m);
          else
            ++d->damaged_[kClockChannel];
        },
        this));
    subs_.back()->setQueueCapacity(1 << 20);
  }
  for (auto& in : node_.inputs_) {
    detail::InputSlot* slot = in.get();
    subs_.push_back(lcm_.subscribeFunction(
        in->spec.channel,
        +[](const lcm::ReceiveBuffer* rbuf, const std::string&, detail::InputSlot* s) {
          s->receive(rbuf);
        },
        slot));
    // liblcm drops messages beyond 30 queued per subscription by default; a
    // dropped required input would stall the lockstep, so never drop.
    subs_.back()->setQueueCapacity(1 << 20);
  }
  if (node_.fault_input_) {
    subs_.push_back(lcm_.subscribeFunction(
        kSilentChannel,
        +[](const lcm::ReceiveBuffer* rbuf, const std::string& ch, NodeDriver* d) {
          sim_silent_t m;
          if (safe_decode(rbuf, m))
            d->on_silent(rbuf, ch, &m);
          else
            ++d->damaged_[kSilentChannel];
        },
        this));
    subs_.back()->setQueueCapacity(1 << 20);
  }
  for (auto& in : node_.inputs_) in->set_receiver(node_.name());
  for (auto& out : node_.outputs_) out->lcm = &lcm_;
  last_clock_ = WallClock::now();
}

void NodeDriver::on_silent(const lcm::ReceiveBuffer*, const std::string&, const sim_silent_t* msg) {
  for (const std::string& ch : msg->channels)
    for (auto& in : node_.inputs_)
      if (in->spec.channel == ch) in->mark_withheld(msg->utime);
}

void NodeDriver::take_faults(int64_t t_us) {
  Input<fault_t>& in = *node_.fault_input_;
  in.advance_to(t_us, -1);
  bool runtime_added = false;
  for (const fault_t& m : in.fresh()) {
    const faults::Fault f = fault_from_message(m);
    const faults::Owner owner = faults::owner_of(f.target);
    const bool mine = owner != faults::Owner::kNone && owner == node_.fault_owner();
    if (!mine && owner != faults::Owner::kRuntime && owner != faults::Owner::kNone) continue;
    FaultCounters& c = node_.fault_counters_;
    const std::string why = fault_refusal(m);
    if (!why.empty()) {
      ++c.rejected;
      std::fprintf(stderr, "[%s] fault refused at t=%.3f s: %s\n", node_.name().c_str(),
                   1e-6 * static_cast<double>(t_us), why.c_str());
      continue;
    }
    ++c.accepted;
    if (f.start_us < t_us && f.kind != faults::Kind::kClear) {
      ++c.late;
      std::fprintf(stderr, "[%s] fault on '%s' (%s) arrived at t=%.3f s, after its start %.3f s\n",
                   node_.name().c_str(), f.target.c_str(), faults::kind_name(f.kind),
                   1e-6 * static_cast<double>(t_us), 1e-6 * static_cast<double>(f.start_us));
    }
    std::fprintf(stderr, "[%s] fault scheduled: '%s' %s value %g value2 %g from %.3f s for %g s\n",
                 node_.name().c_str(), f.target.c_str(), faults::kind_name(f.kind), f.value,
                 f.value2, 1e-6 * static_cast<double>(f.start_us), f.duration_s);
    (owner == faults::Owner::kRuntime ? node_.runtime_faults_ : node_.own_faults_).add(f);
    runtime_added = runtime_added || owner == faults::Owner::kRuntime;
  }
  in.clear_fresh();  // taken: a step still waiting for inputs must not take them twice
  const faults::Schedule& rt = node_.runtime_faults_;
  if (runtime_added) {  // the inputs see channel faults from now on
    silent_target_ = "node:" + node_.name();
    for (auto& slot : node_.inputs_)
      if (slot.get() != node_.fault_input_) slot->channel_faults = &rt;
  }
  if (rt.empty()) return;
  bool silent = false;
  for (const faults::Fault* f : rt.active(silent_target_, t_us))
    silent = silent || f->kind == faults::Kind::kSilent;
  for (auto& out : node_.outputs_) out->muted = silent;
}

void NodeDriver::report_faults() const {
  const FaultCounters& c = node_.fault_counters_;
  if (c.accepted + c.rejected == 0) return;
  std::fprintf(stderr, "[%s] faults: %llu accepted, %llu refused, %llu late\n",
               node_.name().c_str(), static_cast<unsigned long long>(c.accepted),
               static_cast<unsigned long long>(c.rejected),
               static_cast<unsigned long long>(c.late));
  for (const auto& in : node_.inputs_)
    if (in->dropped + in->delayed + in->frozen + in->corrupted > 0)
      std::fprintf(
          stderr, "[%s] channel %s: %llu dropped, %llu delayed, %llu frozen, %llu corrupted\n",
          node_.name().c_str(), in->spec.channel.c_str(),
          static_cast<unsigned long long>(in->dropped),
          static_cast<unsigned long long>(in->delayed), static_cast<unsigned long long>(in->frozen),
          static_cast<unsigned long long>(in->corrupted));
  for (const auto& out : node_.outputs_)
    if (out->withheld > 0)
      std::fprintf(stderr, "[%s] output %s: %llu messages withheld (silent)\n",
                   node_.name().c_str(), out->spec.channel.c_str(),
                   static_cast<unsigned long long>(out->withheld));
}

void NodeDriver::report_decode_errors(bool final) {
  for (const auto& [channel, n] : damaged_) {
    if (!final) break;
    std::fprintf(stderr, "[%s] %s: %llu damaged message%s dropped (not a whole %s)\n",
                 node_.name().c_str(), channel.c_str(), static_cast<unsigned long long>(n),
                 n == 1 ? "" : "s", channel == kClockChannel ? "sim_clock_t" : "sim_silent_t");
  }
  for (auto& in : node_.inputs_) {
    if (in->decode_errors == in->decode_errors_reported) continue;
    if (!final && in->decode_errors_reported > 0) continue;
    std::fprintf(stderr,
                 "[%s] input %s: %llu message%s dropped that %s not a whole %s (another type or "
                 "damaged bytes on the channel)\n",
                 node_.name().c_str(), in->spec.channel.c_str(),
                 static_cast<unsigned long long>(in->decode_errors),
                 in->decode_errors == 1 ? "" : "s", in->decode_errors == 1 ? "is" : "are",
                 in->spec.type.c_str());
    in->decode_errors_reported = in->decode_errors;
  }
}

NodeDriver::~NodeDriver() {
  for (auto* s : subs_) lcm_.unsubscribe(s);
}

void NodeDriver::on_clock(const lcm::ReceiveBuffer*, const std::string&, const sim_clock_t* msg) {
  deliver_clock(*msg);
}

void NodeDriver::deliver_clock(const sim_clock_t& clock) {
  const sim_clock_t* msg = &clock;
  const auto now = WallClock::now();
  last_clock_ = now;
  if (state_ == State::kStopped || state_ == State::kFailed) return;
  if (msg->command == sim_clock_t::COMMAND_STOP) {
    state_ = State::kStopped;
    stop_reason_ = msg->reason;
    node_.finish();
    report_faults();
    report_decode_errors(true);
    return;
  }
  if (state_ == State::kJoining) {
    try {
      tick_period_us_ = msg->tick_period_us;
      for (auto& in : node_.inputs_) in->tick_period_us = tick_period_us_;
      my_period_ticks_ = period_ticks(node_.rate_hz(), tick_period_us_, node_.name());
      for (auto& in : node_.inputs_) {
        input_period_ticks_.push_back(
            in->spec.need == Need::kRequired
                ? period_ticks(in->spec.rate_hz, tick_period_us_,
                               node_.name() + " input " + in->spec.channel)
                : 0);
      }
    } catch (const std::exception& e) {
      fail(e.what());
      return;
    }
    state_ = State::kRunning;
  }
  realtime_ = msg->mode == sim_clock_t::MODE_REALTIME;
  if (msg->tick % my_period_ticks_ != 0) return;
  if (pending_tick_ && !realtime_) {
    fail("tick " + std::to_string(msg->tick) + " arrived before tick " +
         std::to_string(*pending_tick_) + " was computed");
    return;
  }
  pending_tick_ = msg->tick;  // realtime: a step still waiting is overtaken
  pending_since_ = now;
  try_step(now);
}

void NodeDriver::try_step(WallClock::time_point now) {
  const int64_t tick = *pending_tick_;
  const int64_t t_us = tick * tick_period_us_;
  bool ready = true;
  std::string missing;
  int64_t missing_stamp = -1;
  if (node_.fault_input_) take_faults(t_us);
  for (size_t i = 0; i < node_.inputs_.size(); ++i) {
    auto& in = *node_.inputs_[i];
    const int64_t expected = (input_period_ticks_[i] > 0 && !realtime_)
                                 ? expected_stamp_us(tick, input_period_ticks_[i], tick_period_us_)
                                 : -1;
    if (!in.advance_to(t_us, expected)) {
      ready = false;
      missing = in.spec.channel;
      missing_stamp = expected;
    }
  }
  report_decode_errors(false);
  if (!ready) {
    if (seconds(now - pending_since_) > options_.input_timeout_s) {
      std::ostringstream s;
      s << "waited " << options_.input_timeout_s << " s for " << missing << " stamped "
        << missing_stamp << " us (needed for tick " << tick << "); is its publisher alive?";
      fail(s.str());
    }
    return;
  }
  for (auto& out : node_.outputs_) out->utime_us = t_us;
  TickContext ctx;
  ctx.tick = tick;
  ctx.utime_us = t_us;
  ctx.tick_period_us = tick_period_us_;
  ctx.step_period_us = my_period_ticks_ * tick_period_us_;
  ctx.realtime = realtime_;
  const auto t0 = WallClock::now();
  try {
    node_.step(ctx);
  } catch (const std::exception& e) {
    fail("step at t=" + std::to_string(ctx.t_s()) + " s failed: " + e.what());
    return;
  }
  const int64_t compute_us =
      std::chrono::duration_cast<std::chrono::microseconds>(WallClock::now() - t0).count();
  if (!node_.outputs_.empty() && node_.outputs_.front()->muted) {
    // Null message: the periodic outputs due now were withheld, so nobody waits for them.
    sim_silent_t m;
    m.utime = t_us;
    m.node = node_.name();
    for (auto& out : node_.outputs_)
      if (out->spec.rate_hz > 0.0 && ctx.due(out->spec.rate_hz))
        m.channels.push_back(out->spec.channel);
    m.n_channels = static_cast<int16_t>(m.channels.size());
    lcm_.publish(kSilentChannel, &m);
  }
  for (auto& in : node_.inputs_) in->clear_fresh();
  ++steps_;
  if (node_.end_request()) {
    ack(tick_ack_t::STATUS_END_RUN, *node_.end_request(), compute_us);
  } else {
    ack(tick_ack_t::STATUS_OK, "", compute_us);
  }
  pending_tick_.reset();
}

void NodeDriver::ack(int8_t status, const std::string& reason, int64_t compute_us) {
  tick_ack_t a;
  a.tick = pending_tick_.value_or(-1);
  a.utime = a.tick < 0 ? 0 : a.tick * tick_period_us_;
  a.node = node_.name();
  a.status = status;
  a.reason = reason;
  a.compute_us = compute_us;
  send_control(kAckChannel, a);
}

template <class T>
void NodeDriver::send_control(const char* channel, const T& msg) {
  if (!options_.control_sink) {
    control_.publish(channel, &msg);
    return;
  }
  std::vector<uint8_t> bytes(msg.getEncodedSize());
  msg.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  options_.control_sink(channel, bytes.data(), static_cast<int>(bytes.size()));
}

void NodeDriver::fail(const std::string& why) {
  state_ = State::kFailed;
  failure_ = why;
  std::fprintf(stderr, "[%s] error: %s\n", node_.name().c_str(), why.c_str());
  ack(tick_ack_t::STATUS_ERROR, why, 0);
  pending_tick_.reset();
}

void NodeDriver::poll(WallClock::time_point now) {
  switch (state_) {
    case State::kJoining:
      if (seconds(now - last_join_) >= options_.join_interval_s) {
        node_join_t j;
        j.utime = 0;
        j.node = node_.name();
        j.rate_hz = node_.rate_hz();
        j.pid = static_cast<int32_t>(::getpid());
        send_control(kJoinChannel, j);
        last_join_ = now;
      }
      [[fallthrough]];
    case State::kRunning:
      if (pending_tick_) try_step(now);
      if (state_ != State::kFailed && seconds(now - last_clock_) > options_.clock_timeout_s) {
        fail("no SIM_CLOCK from the clock master for " + std::to_string(options_.clock_timeout_s) +
             " s");
      }
      break;
    default:
      break;
  }
}

}  // namespace auvsil::runtime
