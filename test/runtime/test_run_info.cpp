// RUN_INFO (run_info_t) built from a scenario and validated: the origin exactly as the scenario
// gives it, the local frame's PROJ string as auvsil.charts writes it, "no origin" for a
// scenario without one, and bad origins refused at load naming the field.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "auvsil/config/scenario.hpp"
#include "auvsil/corrupt_gen.hpp"
#include "auvsil/runtime/errors.hpp"
#include "auvsil/runtime/run_info.hpp"

using namespace auvsil;

namespace {
const std::string kSrc = AUVSIL_SOURCE_DIR;

std::string write_scenario(const std::string& name, const std::string& extra) {
  const auto dir = std::filesystem::temp_directory_path() / "auvsil_run_info_test";
  std::filesystem::create_directories(dir);
  const auto path = dir / (name + ".yaml");
  std::ofstream(path) << "name: " << name << "\n"
                      << "terrain: {bottom: " << kSrc
                      << "/config/scenarios/terrain/flat_150m.asc, ice: " << kSrc
                      << "/config/scenarios/terrain/level_ice_ice.asc}\n"
                      << "start: {north_m: -20.0, east_m: 5.0, depth_m: 60, heading_deg: 0}\n"
                      << "waypoints:\n  - {north_m: 180.0, east_m: 0.0, altitude_m: 20.0}\n"
                      << "seed: 42\n"
                      << extra;
  return path.string();
}

std::string load_error(const std::string& path) {
  try {
    config::load_scenario(path);
  } catch (const runtime::ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(RunInfo, CarriesTheScenariosOriginAndIdentity) {
  const auto sc = config::load_scenario(
      write_scenario("geo", "origin: {lat_deg: 48.2389, lon_deg: -125.7833}\n"));
  const run_info_t m = runtime::make_run_info(&sc);
  EXPECT_EQ(m.scenario_name, "geo");
  EXPECT_EQ(m.seed, 42);
  EXPECT_EQ(m.bottom_grid, "flat_150m.asc");  // file names only: the log is the same anywhere
  EXPECT_EQ(m.ice_grid, "level_ice_ice.asc");
  EXPECT_EQ(m.origin_kind, run_info_t::ORIGIN_WGS84);
  EXPECT_EQ(m.origin_lat_deg, 48.2389);  // exactly the scenario's number
  EXPECT_EQ(m.origin_lon_deg, -125.7833);
  EXPECT_EQ(m.frame_proj,
            "+proj=tmerc +lat_0=48.2389 +lon_0=-125.7833 +k=1 +x_0=0 +y_0=0 +datum=WGS84 "
            "+units=m +no_defs");
  EXPECT_EQ(runtime::run_info_problem(m), "");

  // Through the wire and back, unchanged.
  std::vector<uint8_t> buf(static_cast<size_t>(m.getEncodedSize()));
  ASSERT_EQ(m.encode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  run_info_t back;
  ASSERT_EQ(back.decode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  EXPECT_EQ(back.origin_lat_deg, m.origin_lat_deg);
  EXPECT_EQ(back.frame_proj, m.frame_proj);
  EXPECT_EQ(back.ice_grid, m.ice_grid);
}

TEST(RunInfo, NoOriginIsSaidNeverInvented) {
  const auto sc = config::load_scenario(write_scenario("metres", ""));
  ASSERT_FALSE(sc.origin.has_value());
  const run_info_t m = runtime::make_run_info(&sc);
  EXPECT_EQ(m.origin_kind, run_info_t::ORIGIN_NONE);
  EXPECT_EQ(m.origin_lat_deg, 0.0);
  EXPECT_EQ(m.origin_lon_deg, 0.0);
  EXPECT_EQ(m.frame_proj, "");
  EXPECT_EQ(m.scenario_name, "metres");
  EXPECT_EQ(runtime::run_info_problem(m), "");
  // No scenario at all (a plant run by hand): no origin, no identity.
  const run_info_t none = runtime::make_run_info(nullptr);
  EXPECT_EQ(none.origin_kind, run_info_t::ORIGIN_NONE);
  EXPECT_EQ(none.bottom_grid, "");
  EXPECT_EQ(runtime::run_info_problem(none), "");
}

TEST(RunInfo, BadOriginsAreRefusedAtLoadNamingTheField) {
  struct Case {
    const char* name;
    const char* yaml;
    const char* field;
  };
  for (const Case& c : {
           Case{"lat_nan", "origin: {lat_deg: .nan, lon_deg: 5.0}\n", "origin.lat_deg"},
           Case{"lat_high", "origin: {lat_deg: 95.0, lon_deg: 5.0}\n", "origin.lat_deg"},
           Case{"lat_inf", "origin: {lat_deg: -.inf, lon_deg: 5.0}\n", "origin.lat_deg"},
           Case{"lon_nan", "origin: {lat_deg: 60.0, lon_deg: .nan}\n", "origin.lon_deg"},
           Case{"lon_low", "origin: {lat_deg: 60.0, lon_deg: -180.5}\n", "origin.lon_deg"},
           Case{"lon_missing", "origin: {lat_deg: 60.0}\n", "origin.lon_deg"},
           Case{"lat_text", "origin: {lat_deg: north, lon_deg: 5.0}\n", "origin.lat_deg"},
           Case{"extra_key", "origin: {lat_deg: 60.0, lon_deg: 5.0, height_m: 3}\n",
                "origin.height_m"},
           Case{"not_a_map", "origin: 60.0\n", "origin"},
       }) {
    const std::string path = write_scenario(c.name, c.yaml);
    const std::string err = load_error(path);
    EXPECT_NE(err.find(path), std::string::npos) << c.name << ": " << err;
    EXPECT_NE(err.find(c.field), std::string::npos) << c.name << ": " << err;
  }
  // The edges of the ranges load (the same as auvsil.scenario's).
  const auto edge =
      config::load_scenario(write_scenario("edges", "origin: {lat_deg: -85.0, lon_deg: 360.0}\n"));
  ASSERT_TRUE(edge.origin.has_value());
  EXPECT_EQ(runtime::run_info_problem(runtime::make_run_info(&edge)), "");
}

TEST(RunInfo, ValidationNamesTheBadField) {
  const auto sc =
      config::load_scenario(write_scenario("geo2", "origin: {lat_deg: 60.5, lon_deg: 5.25}\n"));
  const run_info_t good = runtime::make_run_info(&sc);
  ASSERT_EQ(runtime::run_info_problem(good), "");

  run_info_t m = good;
  corrupt_to_nan(m);  // the runtime's "corrupt" channel fault: every double NaN
  EXPECT_NE(runtime::run_info_problem(m).find("origin_lat_deg"), std::string::npos);
  m = good;
  m.origin_lon_deg = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(runtime::run_info_problem(m).find("origin_lon_deg"), std::string::npos);
  m = good;
  m.origin_lat_deg = 85.5;
  m.frame_proj = runtime::local_frame_proj(85.5, 5.25);
  EXPECT_NE(runtime::run_info_problem(m).find("origin_lat_deg"), std::string::npos);
  m = good;
  m.origin_lon_deg = 5.26;  // the frame no longer the origin's
  EXPECT_NE(runtime::run_info_problem(m).find("frame_proj"), std::string::npos);
  m = good;
  m.origin_kind = 7;
  EXPECT_NE(runtime::run_info_problem(m).find("origin_kind"), std::string::npos);
  m = good;
  m.origin_kind = run_info_t::ORIGIN_NONE;  // "none" with an origin left in it
  EXPECT_NE(runtime::run_info_problem(m).find("ORIGIN_NONE"), std::string::npos);
  run_info_t none = runtime::make_run_info(nullptr);
  corrupt_to_nan(none);
  EXPECT_NE(runtime::run_info_problem(none), "");
}

TEST(RunInfo, FrameProjIsTenSignificantDigitsAsPythonWritesIt) {
  EXPECT_EQ(runtime::local_frame_proj(60.0, 5.0),
            "+proj=tmerc +lat_0=60 +lon_0=5 +k=1 +x_0=0 +y_0=0 +datum=WGS84 +units=m +no_defs");
  const std::string p = runtime::local_frame_proj(-12.3456789012345, 359.5);
  EXPECT_EQ(p.rfind("+proj=tmerc +lat_0=-12.3456789 +lon_0=359.5 +k=1 ", 0), 0u) << p;
}
