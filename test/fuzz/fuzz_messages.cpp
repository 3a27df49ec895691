// Fuzz target: every LCM message handler, decode plus validation, per type. Every node
// (plant, sonar, navigation sensors, gnc on aided inertial navigation, cas, all flying
// config/scenarios/lawnmower_ains.yaml, and a second gnc on ideal navigation flying
// lawnmower.yaml) runs under its real NodeDriver on one memq:// bus with a clock master, in
// real-time mode (no input is waited for), so a
// message reaches exactly the code it reaches in a run: the runtime's decoder, the channel's
// consumers and the node's own checks.
//
// Input: a sequence of records  [selector][length lo][length hi][length bytes]. selector % N
// picks the channel from every channel a node or the master subscribes (the nodes' inputs,
// FAULTS, SIM_SILENT, SIM_JOIN, SIM_ACK); with selector bit 7 set the record's bytes 8..15 (the
// utime of every auvsil type) are replaced by the stamp just before the next tick, so the
// message comes into view. After the records the nodes run three ticks. A node whose step
// throws, a crash or a sanitizer report is a finding.
#include <cstring>
#include <map>
#include <memory>
#include <set>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "auvsil/cas/cas_node.hpp"
#include "auvsil/config/scenario.hpp"
#include "auvsil/gnc/gnc_node.hpp"
#include "auvsil/plant/plant_node.hpp"
#include "auvsil/runtime/lockstep.hpp"
#include "auvsil/sensors/nav_sensors_node.hpp"
#include "auvsil/sensors/sonar_node.hpp"
#include "fuzz_common.hpp"

namespace {

using namespace auvsil;

constexpr int64_t kTickUs = 20000;
// The fuzzer reuses one set of nodes for many inputs (building them loads grids and solves the
// autopilots' Riccati equations); the replay build gives every input fresh nodes, so a
// reproducer replays the same way each time.
#ifdef AUVSIL_FUZZING
constexpr int kInputsPerRig = 500;
#else
constexpr int kInputsPerRig = 1;
#endif

struct Rig {
  lcm::LCM lcm{"memq://"};
  std::vector<std::unique_ptr<runtime::NodeBase>> nodes;
  std::vector<std::unique_ptr<runtime::NodeDriver>> drivers;
  std::unique_ptr<runtime::ClockMaster> master;
  std::vector<std::string> channels;
  int64_t tick = -1;
  int inputs = 0;

  Rig() {
    const std::string config_dir = fuzz::source_dir() + "/config";
    const auto args_for = [&](const std::string& scenario) {
      return std::map<std::string, std::string>{{"scenario", config_dir + "/scenarios/" + scenario},
                                                {"config_dir", config_dir},
                                                {"config-dir", config_dir}};
    };
    nodes.push_back(plant::make_plant_node());
    nodes.push_back(sensors::make_sonar_node());
    nodes.push_back(sensors::make_nav_sensors_node());
    nodes.push_back(gnc::make_gnc_node(false, gnc::NavigationMode::kAins));
    nodes.push_back(gnc::make_gnc_node(false, gnc::NavigationMode::kIdeal));
    nodes.back()->set_name("gnc_ideal");
    nodes.push_back(cas::make_cas_node());
    std::set<std::string> chans = {"FAULTS", runtime::kSilentChannel, runtime::kJoinChannel,
                                   runtime::kAckChannel};
    runtime::MasterOptions mo;
    for (auto& n : nodes) {
      // gnc_ideal flies the same route on ideal navigation (lawnmower.yaml).
      n->configure(args_for(n->name() == "gnc_ideal" ? "lawnmower.yaml" : "lawnmower_ains.yaml"));
      mo.participants.push_back(n->name());
      for (const runtime::ChannelSpec& c : n->interface())
        if (c.subscribe) chans.insert(c.channel);
    }
    channels.assign(chans.begin(), chans.end());
    if (std::getenv("AUVSIL_FUZZ_PRINT_CHANNELS"))  // selector -> channel, for make_seeds.py
      for (const std::string& c : channels) std::printf("%s\n", c.c_str());
    runtime::DriverOptions dopt;
    dopt.control_sink = [](const std::string&, const void*, int) {};
    for (auto& n : nodes)
      drivers.push_back(std::make_unique<runtime::NodeDriver>(*n, lcm, lcm, dopt));
    master = std::make_unique<runtime::ClockMaster>(lcm, nullptr, mo);
    run_ticks(1);
  }

  void pump() {
    while (lcm.handleTimeout(0) > 0) {
    }
  }

  void run_ticks(int n) {
    for (int i = 0; i < n; ++i) {
      ++tick;
      sim_clock_t c;
      c.utime = tick * kTickUs;
      c.tick = tick;
      c.tick_period_us = kTickUs;
      c.mode = sim_clock_t::MODE_REALTIME;
      c.command = sim_clock_t::COMMAND_TICK;
      for (size_t k = 0; k < drivers.size(); ++k) {
        drivers[k]->deliver_clock(c);
        if (drivers[k]->state() == runtime::NodeDriver::State::kFailed)
          fuzz::fuzz_fail(nodes[k]->name() + " failed: " + drivers[k]->failure());
        pump();
      }
    }
  }

  void feed(const uint8_t* data, size_t size) {
    size_t pos = 0;
    std::vector<uint8_t> msg;
    while (pos + 3 <= size) {
      const uint8_t sel = data[pos];
      const size_t len = std::min<size_t>(data[pos + 1] | (data[pos + 2] << 8), size - pos - 3);
      msg.assign(data + pos + 3, data + pos + 3 + len);
      pos += 3 + len;
      if ((sel & 0x80) && msg.size() >= 16) {
        const int64_t stamp = (tick + 1) * kTickUs - 1;
        for (int b = 0; b < 8; ++b) msg[8 + b] = static_cast<uint8_t>(stamp >> (56 - 8 * b));
      }
      const std::string& ch = channels[(sel & 0x7f) % channels.size()];
      if (ch == runtime::kJoinChannel || ch == runtime::kAckChannel)
        master->on_control_message(ch, msg.data(), static_cast<int>(msg.size()));
      else
        lcm.publish(ch, msg.data(), static_cast<unsigned int>(msg.size()));
      pump();
    }
    run_ticks(3);
  }
};

std::unique_ptr<Rig> rig;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (!rig || rig->inputs >= kInputsPerRig) {
    rig.reset();
    try {
      rig = std::make_unique<Rig>();
    } catch (const std::exception& e) {
      fuzz::fuzz_fail(std::string("the nodes cannot be set up: ") + e.what());
    }
  }
  ++rig->inputs;
  rig->feed(data, size);
  return 0;
}
