// auvsil_replay: drives chosen nodes from a recorded run log (tools/sil.sh replay-into,
// docs/replay.md). A lockstep participant ("replay", 50 Hz) that publishes the log's
// messages on every channel the chosen nodes do not publish themselves, each with its own
// recorded utime, so the nodes meet exactly the stamps they met in the recorded run.
//
// When: the recorded run's publisher sent its stamp-t_k message during tick k, before
// acknowledging k; a subscriber takes it at a later tick (only stamps < t_k are seen at
// tick k). The replayer does the same: at tick k it publishes every message stamped before
// t_{k+1} and only then acknowledges, so the master cannot publish tick k+1, the first tick
// that may use those messages, before they are on the bus. Sporadic inputs (FAULTS) thus
// come into view at the same tick as in the recorded run.
//
// Missing stamps: --periodic CH:HZ names the chosen nodes' required inputs that come from
// the log. When the log holds no message stamped t_k on such a channel at a tick k where it
// is due (a log mutated with --drop or --delay, a run cut short), the replayer publishes a
// null message (sim_silent_t, node "replay") for that stamp, so the nodes go on without it
// instead of waiting for it until their input timeout.
//
// Not replayed: SIM_CLOCK, SIM_JOIN, SIM_ACK (the run's own lockstep), LCM_SELF_TEST, the
// channels of --skip-channels (what the chosen nodes publish), SIM_SILENT messages of the
// nodes in --skip-nodes (the chosen nodes announce their own), and events too short to
// hold a fingerprint and a utime (every auvsil message starts with int64_t utime).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <set>
#include <sstream>

#include "auvsil/actuator_cmd_t.hpp"
#include "auvsil/autopilot_ref_t.hpp"
#include "auvsil/cas_status_t.hpp"
#include "auvsil/clearance_t.hpp"
#include "auvsil/fault_t.hpp"
#include "auvsil/guidance_t.hpp"
#include "auvsil/run_info_t.hpp"
#include "auvsil/runtime/cli.hpp"
#include "auvsil/runtime/lockstep.hpp"
#include "auvsil/runtime/node.hpp"
#include "auvsil/runtime/run_info.hpp"
#include "auvsil/sim_silent_t.hpp"
#include "auvsil/sonar_image_t.hpp"
#include "auvsil/sonar_ranges_t.hpp"
#include "auvsil/sonar_truth_t.hpp"
#include "auvsil/vehicle_state_t.hpp"

namespace auvsil::runtime {
namespace {

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream s(text);
  std::string item;
  while (std::getline(s, item, ',')) {
    item.erase(0, item.find_first_not_of(" \t"));
    item.erase(item.find_last_not_of(" \t") + 1);
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

// Every auvsil message starts with its 8-byte fingerprint and then int64_t utime.
int64_t read_utime(const uint8_t* data) {
  uint64_t v = 0;
  for (int i = 8; i < 16; ++i) v = (v << 8) | data[i];
  return static_cast<int64_t>(v);
}

class LogReplayer : public NodeBase {
 public:
  LogReplayer()
      : NodeBase("replay", 50.0,
                 "replays a recorded run log (tools/sil.sh replay-into): publishes the log's "
                 "messages on every channel the chosen nodes do not publish, each at the tick "
                 "of its own recorded utime",
                 false),
        faults_(add_output<fault_t>(
            "FAULTS", 0.0, "the log's faults, at their recorded stamps (the nodes apply them)")),
        silent_(add_output<sim_silent_t>(
            "SIM_SILENT", 0.0,
            "the log's null messages of the nodes not replayed into; null messages of "
            "'replay' for due --periodic stamps the log lacks")) {
    const std::string what = "from the log at its recorded utime, unless --skip-channels names it";
    add_output<vehicle_state_t>("STATE_TRUTH", 0.0, what);
    add_output<clearance_t>("CLEARANCE_TRUTH", 0.0, what);
    add_output<run_info_t>(kRunInfoChannel, 0.0, what);
    add_output<sonar_ranges_t>("SONAR_RANGES", 0.0, what);
    add_output<sonar_truth_t>("SONAR_TRUTH", 0.0, what);
    add_output<sonar_image_t>("FLS_IMAGE", 0.0, what);
    add_output<vehicle_state_t>("STATE_EST", 0.0, what);
    add_output<actuator_cmd_t>("ACTUATOR_CMD", 0.0, what);
    add_output<guidance_t>("GUIDANCE", 0.0, what);
    add_output<autopilot_ref_t>("AUTOPILOT_REF", 0.0, what);
    add_output<cas_status_t>("CAS_STATUS", 0.0, what + " (any other channel of the log too)");
  }

  std::vector<std::pair<std::string, std::string>> options() const override {
    return {
        {"--log FILE", "run log to replay (run.lcmlog of tools/sil.sh run, or a mutated one)"},
        {"--skip-channels LIST", "comma-separated channels not to replay (the chosen nodes')"},
        {"--skip-nodes LIST", "comma-separated nodes whose SIM_SILENT messages are not replayed"},
        {"--periodic LIST",
         "CHANNEL:HZ,... required inputs from the log: a due stamp the log lacks is "
         "published as a null message (SIM_SILENT) so the nodes do not wait for it"}};
  }

  void configure(const std::map<std::string, std::string>& args) override {
    path_ = arg_text(args, "log", "");
    if (path_.empty()) throw ConfigError("--log FILE is required");
    std::set<std::string> skip = {kClockChannel, kJoinChannel, kAckChannel, "LCM_SELF_TEST"};
    for (const auto& c : split_list(arg_text(args, "skip-channels", ""))) skip.insert(c);
    std::set<std::string> skip_nodes;
    for (const auto& n : split_list(arg_text(args, "skip-nodes", ""))) skip_nodes.insert(n);
    for (const auto& item : split_list(arg_text(args, "periodic", ""))) {
      const auto colon = item.rfind(':');
      char* end = nullptr;
      const double hz = colon == std::string::npos ? 0.0 : std::strtod(&item[colon + 1], &end);
      if (colon == std::string::npos || colon == 0 || end == &item[colon + 1] || *end != '\0')
        throw ConfigError("--periodic: '" + item + "' is not CHANNEL:HZ");
      Periodic p;
      p.channel = item.substr(0, colon);
      p.rate_hz = hz;
      if (!(hz > 0.0)) throw ConfigError("--periodic " + p.channel + ": the rate must be > 0 Hz");
      periodic_.push_back(p);
    }

    lcm::LogFile log(path_, "r");
    if (!log.good()) throw ConfigError(path_ + ": cannot read the log");
    int64_t index = 0;
    std::map<std::string, int64_t> skipped;
    while (const lcm::LogEvent* ev = log.readNextEvent()) {
      ++index;
      if (skip.count(ev->channel)) {
        ++skipped[ev->channel];
        continue;
      }
      if (ev->datalen < 16) {  // no fingerprint and utime: it has no place in time
        ++skipped[ev->channel + " (no utime)"];
        continue;
      }
      const auto* data = static_cast<const uint8_t*>(ev->data);
      if (ev->channel == kSilentChannel) {
        sim_silent_t s;
        if (!safe_decode(ev->data, ev->datalen, s))
          throw ConfigError(path_ + ": event " + std::to_string(index) +
                            " on SIM_SILENT is not a sim_silent_t");
        if (skip_nodes.count(s.node)) {
          ++skipped["SIM_SILENT of " + s.node];
          continue;
        }
      }
      Event e;
      e.utime = read_utime(data);
      e.channel = ev->channel;
      e.data.assign(data, data + ev->datalen);
      events_.push_back(std::move(e));
    }
    if (index == 0) throw ConfigError(path_ + ": not an LCM log, or an empty one (no event)");
    std::stable_sort(events_.begin(), events_.end(),
                     [](const Event& a, const Event& b) { return a.utime < b.utime; });
    std::map<std::string, int64_t> counts;
    for (const Event& e : events_) ++counts[e.channel];
    for (Periodic& p : periodic_) {
      if (!counts.count(p.channel))
        throw ConfigError(path_ + ": no message on " + p.channel +
                          ", an input the chosen nodes require");
      for (const Event& e : events_)
        if (e.channel == p.channel) p.stamps.insert(e.utime);
    }
    // Stamps the log's own (replayed) null messages already announce are not missing.
    for (const Event& e : events_) {
      if (e.channel != kSilentChannel) continue;
      sim_silent_t s;
      if (!safe_decode(e.data.data(), static_cast<int>(e.data.size()), s)) continue;
      for (Periodic& p : periodic_)
        if (std::find(s.channels.begin(), s.channels.end(), p.channel) != s.channels.end())
          p.stamps.insert(s.utime);
    }
    std::string list;
    for (const auto& [c, n] : counts) list += " " + c + " " + std::to_string(n);
    std::fprintf(stderr, "[replay] %s: %zu messages to replay:%s\n", path_.c_str(), events_.size(),
                 list.c_str());
    list.clear();
    for (const auto& [c, n] : skipped) list += " " + c + " " + std::to_string(n);
    if (!list.empty()) std::fprintf(stderr, "[replay] not replayed:%s\n", list.c_str());
  }

  void step(const TickContext& ctx) override {
    // Every message stamped before t_{k+1}: published now, before this tick's acknowledgement.
    const int64_t until = ctx.utime_us + ctx.tick_period_us;
    lcm::LCM* lcm = faults_.lcm;
    while (next_ < events_.size() && events_[next_].utime < until) {
      const Event& e = events_[next_++];
      lcm->publish(e.channel, e.data.data(), static_cast<unsigned>(e.data.size()));
      ++published_;
    }
    sim_silent_t null;
    for (Periodic& p : periodic_) {
      if (p.period_ticks == 0)
        p.period_ticks = period_ticks(p.rate_hz, ctx.tick_period_us, "--periodic " + p.channel);
      if (ctx.tick % p.period_ticks != 0 || p.stamps.count(ctx.utime_us)) continue;
      null.channels.push_back(p.channel);
      ++p.missing;
      if (p.first_missing_us < 0) p.first_missing_us = ctx.utime_us;
    }
    if (!null.channels.empty()) {
      null.node = name();
      null.n_channels = static_cast<int16_t>(null.channels.size());
      silent_.publish(null);  // stamped t_k
    }
  }

  void finish() override {
    std::fprintf(stderr, "[replay] %lld of %zu messages replayed\n",
                 static_cast<long long>(published_), events_.size());
    for (const Periodic& p : periodic_)
      if (p.missing > 0)
        std::fprintf(stderr,
                     "[replay] %s: %lld due stamps not in the log (first at %.3f s): "
                     "published as null messages (SIM_SILENT)\n",
                     p.channel.c_str(), static_cast<long long>(p.missing),
                     1e-6 * static_cast<double>(p.first_missing_us));
  }

 private:
  struct Event {
    int64_t utime = 0;
    std::string channel;
    std::vector<uint8_t> data;
  };
  struct Periodic {
    std::string channel;
    double rate_hz = 0.0;
    int64_t period_ticks = 0;  // from the first tick's period
    std::set<int64_t> stamps;
    int64_t missing = 0;
    int64_t first_missing_us = -1;
  };
  Output<fault_t>& faults_;
  Output<sim_silent_t>& silent_;
  std::string path_;
  std::vector<Event> events_;
  std::vector<Periodic> periodic_;
  size_t next_ = 0;
  int64_t published_ = 0;
};

}  // namespace
}  // namespace auvsil::runtime

int main(int argc, char** argv) {
  return auvsil::runtime::run_node_main(
      argc, argv, [] { return std::make_unique<auvsil::runtime::LogReplayer>(); });
}
