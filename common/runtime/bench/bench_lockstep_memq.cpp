// Lockstep ticks per second with N test participants on memq:// in one process
// (the single-process host). tools/bench_lockstep.py prints it beside the
// multi-process udpm figure and a Python reference.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "auvsil/runtime/host.hpp"
#include "auvsil/runtime/testnode.hpp"

using namespace auvsil::runtime;

int main(int argc, char** argv) {
  const int participants = argc > 1 ? std::atoi(argv[1]) : 4;
  const int ticks = argc > 2 ? std::atoi(argv[2]) : 200000;
  const bool with_data = argc > 3 && std::string(argv[3]) == "data";
  HostOptions opt;
  opt.master.tick_period_us = 20000;
  opt.master.max_time_s = (ticks - 1) * 0.02;
  Host host(opt);
  for (int i = 0; i < participants; ++i) {
    TestNodeConfig c;
    c.name = "p" + std::to_string(i);
    if (with_data) {
      c.publish = "T" + std::to_string(i);
      c.inputs = {{"T" + std::to_string((i + 1) % participants), 50.0}};
    }
    host.add(std::make_unique<TestNode>(c));
  }
  const auto t0 = std::chrono::steady_clock::now();
  const auto s = host.run();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf(
      "{\"participants\": %d, \"ticks\": %lld, \"wall_s\": %.4f, \"ticks_per_s\": %.0f, "
      "\"status\": \"%s\"}\n",
      participants, static_cast<long long>(s.ticks), wall, s.ticks / wall, s.status.c_str());
  return s.status == "ended" ? 0 : 1;
}
