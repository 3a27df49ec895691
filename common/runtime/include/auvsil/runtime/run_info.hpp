// RUN_INFO (run_info_t): the run's identity and the geographic place of its local frame,
// built from the scenario the run flies (docs/design.md "Channels", docs/charts.md). The
// plant publishes it at tick 0 and every 10 s of simulated time.
#pragma once

#include <string>

#include "auvsil/config/scenario.hpp"
#include "auvsil/run_info_t.hpp"

namespace auvsil::runtime {

inline constexpr const char* kRunInfoChannel = "RUN_INFO";
inline constexpr double kRunInfoRateHz = 0.1;  // every 10 s of simulated time, from tick 0

// The PROJ string of the local frame on an origin (transverse Mercator on WGS 84 centred on
// it, k0 = 1), character for character as auvsil.charts.LocalFrame.proj4 writes it.
std::string local_frame_proj(double lat_deg, double lon_deg);

// The message for a scenario (utime 0; the publisher stamps it). Without a scenario, or for
// a scenario without `origin`: ORIGIN_NONE, lat/lon 0 and no frame, never an invented origin.
run_info_t make_run_info(const config::Scenario* scenario);

// "" when m is a well-formed RUN_INFO, else what is wrong with it, naming the field: a
// non-finite or out-of-range origin, an unknown origin_kind, a frame_proj that is not the
// origin's, an ORIGIN_NONE that carries an origin.
std::string run_info_problem(const run_info_t& m);

}  // namespace auvsil::runtime
