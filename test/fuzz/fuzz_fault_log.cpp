// Fuzz target: the fault-log reader of auvsil_faults and auvsil_host --faults
// (runtime::read_fault_log): an LCM log whose FAULTS events are fault_t. It may only refuse with
// ConfigError naming the file; what it accepts must be faults the fault model takes.
#include "auvsil/faults/faults.hpp"
#include "auvsil/runtime/errors.hpp"
#include "auvsil/runtime/fault_replayer.hpp"
#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace auvsil;
  const std::string path = fuzz::write_scratch("fuzz.lcmlog", data, size);
  try {
    for (const fault_t& f : runtime::read_fault_log(path)) {
      const std::string why = faults::check(runtime::fault_from_message(f));
      if (!why.empty()) fuzz::fuzz_fail("read_fault_log accepted a fault check refuses: " + why);
    }
  } catch (const runtime::ConfigError& e) {
    if (std::string(e.what()).find(path) == std::string::npos)
      fuzz::fuzz_fail(std::string("a refusal that names no file: ") + e.what());
  } catch (const std::exception& e) {
    fuzz::fuzz_fail(std::string("not a ConfigError: ") + e.what());
  }
  return 0;
}
