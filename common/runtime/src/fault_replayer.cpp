// Fault-log replay (see fault_replayer.hpp).
#include "auvsil/runtime/fault_replayer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "auvsil/faults/faults.hpp"
#include "auvsil/runtime/cli.hpp"

namespace auvsil::runtime {
namespace {

constexpr int64_t kLeadUs = 1'000'000;  // publish a fault 1 s of simulated time ahead

}  // namespace

faults::Fault fault_from_message(const fault_t& m) {
  faults::Fault f;
  f.start_us = m.start_utime;
  f.target = m.target;
  f.kind = m.kind >= 0 && m.kind < faults::kKindCount ? static_cast<faults::Kind>(m.kind)
                                                      : faults::Kind::kClear;
  f.value = m.value;
  f.value2 = m.value2;
  f.duration_s = m.duration_s;
  f.beam_first = m.beam_first;
  f.beam_last = m.beam_last;
  f.seed = static_cast<uint64_t>(m.seed);
  return f;
}

std::string fault_refusal(const fault_t& m) {
  if (m.kind < 0 || m.kind >= faults::kKindCount)
    return "fault on '" + m.target + "': unknown kind " + std::to_string(static_cast<int>(m.kind));
  return faults::check(fault_from_message(m));
}

namespace {
uint32_t be32(const std::vector<uint8_t>& b, size_t at) {
  return (uint32_t{b[at]} << 24) | (uint32_t{b[at + 1]} << 16) | (uint32_t{b[at + 2]} << 8) |
         uint32_t{b[at + 3]};
}

// liblcm allocates whatever length an event header claims before reading the event (up to
// 4 GiB for a damaged header), so every header is checked against the file first.
void check_event_headers(const std::string& path) {
  constexpr std::uintmax_t kMaxBytes = 64u << 20;  // thousands of faults take kilobytes
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (!ec && size > kMaxBytes)
    throw ConfigError(path + ": " + std::to_string(size) +
                      " bytes: too big for a fault log (at most 64 MiB)");
  std::ifstream in(path, std::ios::binary);
  const std::vector<uint8_t> b{std::istreambuf_iterator<char>(in), {}};
  size_t pos = 0;
  for (int64_t whole = 0; pos < b.size(); ++whole) {
    const auto refuse = [&](const std::string& why) {
      throw ConfigError(path + ": not a whole LCM event from byte " + std::to_string(pos) +
                        " on (" + std::to_string(b.size() - pos) + " bytes after " +
                        std::to_string(whole) + " whole events): a fault log cut short or " +
                        "damaged (" + why + ")");
    };
    if (b.size() - pos < 28 || be32(b, pos) != 0xEDA1DA01u) refuse("no event header");
    const uint32_t channel_len = be32(b, pos + 20), data_len = be32(b, pos + 24);
    if (channel_len == 0 || channel_len > 255)
      refuse("a channel name of " + std::to_string(channel_len) + " bytes");
    if (uint64_t{channel_len} + data_len > b.size() - pos - 28)
      refuse("the event claims " + std::to_string(data_len) + " data bytes");
    pos += 28 + channel_len + data_len;
  }
}
}  // namespace

std::vector<fault_t> read_fault_log(const std::string& path) {
  require_readable_file(path, "fault log");
  check_event_headers(path);
  lcm::LogFile log(path, "r");
  if (!log.good()) throw ConfigError(path + ": cannot read the fault log");
  std::vector<fault_t> out;
  int64_t index = 0;
  // liblcm skips bytes that are not an event and stops at a cut one without saying so; a fault
  // log must be whole, so every byte has to belong to an event.
  constexpr long kHeaderBytes = 4 + 8 + 8 + 4 + 4;  // sync, number, utime, channel and data size
  long end_of_last = 0;
  while (const lcm::LogEvent* ev = log.readNextEvent()) {
    ++index;
    const long end = std::ftell(log.getFilePtr());
    const long begin = end - kHeaderBytes - static_cast<long>(ev->channel.size()) - ev->datalen;
    if (begin != end_of_last)
      throw ConfigError(path + ": " + std::to_string(begin - end_of_last) + " bytes before event " +
                        std::to_string(index) + " are not an LCM event (a damaged fault log)");
    end_of_last = end;
    if (ev->channel != "FAULTS") continue;
    fault_t f;
    const std::string where = path + ": event " + std::to_string(index) + " on FAULTS";
    if (!safe_decode(ev->data, ev->datalen, f))
      throw ConfigError(where +
                        " is not a fault_t (a log from an older auvsil? rewrite it "
                        "with python -m auvsil.faults)");
    const std::string why = fault_refusal(f);
    if (!why.empty()) throw ConfigError(where + ": " + why);
    out.push_back(f);
  }
  std::error_code ec;
  const auto size = static_cast<long>(std::filesystem::file_size(path, ec));
  if (!ec && size != end_of_last)
    throw ConfigError(path + ": not a whole LCM event from byte " + std::to_string(end_of_last) +
                      " on (" + std::to_string(size - end_of_last) + " bytes after " +
                      std::to_string(index) + " whole events): a fault log cut short or damaged");
  std::stable_sort(out.begin(), out.end(), [](const fault_t& a, const fault_t& b) {
    return a.start_utime < b.start_utime;
  });
  return out;
}

namespace {
class FaultReplayer : public NodeBase {
 public:
  FaultReplayer()
      : NodeBase("faults", 50.0, "replays the FAULTS channel of a fault log into the run", false),
        out_(add_output<fault_t>("FAULTS", 0.0,
                                 "faults from the log, each published 1 s before its start")) {}

  std::vector<std::pair<std::string, std::string>> options() const override {
    return {{"--log FILE", "LCM log with fault_t events on FAULTS (python -m auvsil.faults)"},
            {"--check", "only check the log's faults, print them and exit (0 = all valid)"},
            {"--list-targets", "print the fault targets and kinds and exit"}};
  }

  void configure(const std::map<std::string, std::string>& args) override {
    const std::string path = arg_text(args, "log", "");
    if (path.empty()) throw ConfigError("--log FILE is required");
    faults_ = read_fault_log(path);
    std::fprintf(stderr, "[faults] %zu faults from %s\n", faults_.size(), path.c_str());
  }

  void step(const TickContext& ctx) override {
    while (next_ < faults_.size() &&
           faults_[next_].start_utime - kLeadUs < ctx.utime_us + ctx.tick_period_us) {
      fault_t f = faults_[next_++];
      out_.publish(f);
    }
  }

 private:
  Output<fault_t>& out_;
  std::vector<fault_t> faults_;
  size_t next_ = 0;
};

}  // namespace

std::unique_ptr<NodeBase> make_fault_replayer() {
  return std::make_unique<FaultReplayer>();
}

}  // namespace auvsil::runtime