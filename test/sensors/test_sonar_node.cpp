// The sonar node on a bus: the single-process host (memq://, real lockstep)
// with a stand-in plant publishing STATE_TRUTH at 50 Hz.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "auvsil/config/scenario.hpp"
#include "auvsil/runtime/host.hpp"
#include "auvsil/sensors/sonar_config.hpp"
#include "auvsil/sensors/sonar_node.hpp"
#include "auvsil/sonar_image_t.hpp"
#include "auvsil/sonar_ranges_t.hpp"
#include "auvsil/vehicle_state_t.hpp"
#include "auvsil/world/scenario_world.hpp"

using namespace auvsil;

namespace {

const std::string kScenario = AUVSIL_SOURCE_DIR "/config/scenarios/level_ice.yaml";

// Runs north at 2 m/s, 20 m above the start's bottom; NaN depth from `nan_from_s`.
class FakePlant : public runtime::NodeBase {
 public:
  explicit FakePlant(double depth, double nan_from_s = 1e9)
      : NodeBase("plant", 50.0, "stand-in plant"),
        depth_(depth),
        nan_from_s_(nan_from_s),
        out_(add_output<vehicle_state_t>("STATE_TRUTH", 50.0, "pose")) {}
  void step(const runtime::TickContext& ctx) override {
    vehicle_state_t s{};
    s.north_m = 2.0 * ctx.t_s();
    s.depth_m = ctx.t_s() >= nan_from_s_ ? std::nan("") : depth_;
    s.pitch_rad = 0.02;
    out_.publish(s);
  }

 private:
  double depth_, nan_from_s_;
  runtime::Output<vehicle_state_t>& out_;
};

struct NodeRun {
  std::vector<sonar_ranges_t> ranges;
  std::vector<sonar_image_t> images;
  std::vector<std::string> raw;  // payload bytes of both channels, in order
  runtime::RunSummary summary;
};

NodeRun run_host(double max_time_s, double nan_from_s = 1e9) {
  NodeRun r;
  runtime::HostOptions opt;
  opt.master.max_time_s = max_time_s;
  opt.tap = [&](const std::string& ch, const void* data, int size) {
    if (ch == "SONAR_RANGES") {
      sonar_ranges_t m;
      EXPECT_GE(m.decode(data, 0, size), 0);
      r.ranges.push_back(m);
    } else if (ch == "FLS_IMAGE") {
      sonar_image_t m;
      EXPECT_GE(m.decode(data, 0, size), 0);
      r.images.push_back(m);
    } else {
      return;
    }
    r.raw.emplace_back(static_cast<const char*>(data), size);
  };
  runtime::Host host(opt);
  auto plant = std::make_unique<FakePlant>(91.4, nan_from_s);
  auto sonar = sensors::make_sonar_node();
  sonar->configure({{"scenario", kScenario}, {"config_dir", AUVSIL_SOURCE_DIR "/config"}});
  host.add(std::move(plant));
  host.add(std::move(sonar));
  r.summary = host.run();
  return r;
}

}  // namespace

TEST(SonarNode, PublishesRangesAt10HzAndImagesAt5Hz) {
  const NodeRun r = run_host(2.0);
  EXPECT_EQ(r.summary.status, "ended") << r.summary.reason;
  ASSERT_GE(r.ranges.size(), 19u);
  EXPECT_LE(r.ranges.size(), 21u);
  EXPECT_NEAR(static_cast<double>(r.images.size()), r.ranges.size() / 2.0, 1.0);
  // Stamps 100 ms apart.
  for (size_t k = 1; k < r.ranges.size(); ++k)
    EXPECT_EQ(r.ranges[k].utime - r.ranges[k - 1].utime, 100000);
  // Before the first state arrived: invalid returns; afterwards the altimeter sees the bottom.
  EXPECT_EQ(r.ranges[0].vertical_altimeter_status, sonar_ranges_t::STATUS_INVALID);
  const config::Scenario sc = config::load_scenario(kScenario);
  const world::World w = world::load_scenario_world(sc);
  const sonar_ranges_t& last = r.ranges.back();
  ASSERT_EQ(last.vertical_altimeter_status, sonar_ranges_t::STATUS_VALID);
  // The state it used is the plant's latest before the tick: north = 2 m/s * (t - 20 ms).
  const double t = 1e-6 * static_cast<double>(last.utime) - 0.02;
  const double n = 2.0 * t + 0.5 * std::cos(0.02) + 0.375 * std::sin(0.02);
  const double z = 91.4 - 0.5 * std::sin(0.02) + 0.375 * std::cos(0.02);
  // The repo's sonar is the realistic one: within 4 sigma of its range noise (plus the
  // emulator's 0.05 m iteration).
  const double expected_m = (w.bottom_depth_m(n, 0.0) - z) / std::cos(0.02);
  const sensors::NoiseConfig noise =
      sensors::load_sonar_config(AUVSIL_SOURCE_DIR "/config/sensors/sonar.yaml").sonar.noise;
  ASSERT_TRUE(noise.enabled);
  const double sigma_m = noise.range_sigma_m + noise.range_sigma_fraction * expected_m;
  EXPECT_NEAR(last.vertical_altimeter_m, expected_m, 0.05 + 4.0 * sigma_m);
  // Under 30 m ice at 91 m depth the top FLS beams see nothing within 50 m, the side-scans the
  // bottom.
  EXPECT_EQ(last.fls_status[44], sonar_ranges_t::STATUS_NO_ECHO);
  EXPECT_DOUBLE_EQ(last.fls_m[44], 50.0);
  EXPECT_EQ(last.sss_port_status, sonar_ranges_t::STATUS_VALID);
  ASSERT_FALSE(r.images.empty());
  const sonar_image_t& im = r.images.back();
  // The repo's default: the echo levels, a palette PNG of beams x range bins (IHDR's width
  // and height, big-endian at bytes 16 and 20), with the picture's geometry beside them.
  EXPECT_EQ(im.encoding, "png-polar");
  EXPECT_GT(im.n_bytes, 1000);
  EXPECT_EQ(im.n_beams, 45);
  EXPECT_EQ(im.data[1], 'P');
  auto be32 = [&](int at) {
    return (im.data[at] << 24) | (im.data[at + 1] << 16) | (im.data[at + 2] << 8) | im.data[at + 3];
  };
  EXPECT_EQ(be32(16), im.n_beams);
  EXPECT_EQ(be32(20), im.n_range_bins);
  EXPECT_EQ(im.data[25], 3);  // colour type: palette
  EXPECT_EQ(im.width_px, 360);
  EXPECT_EQ(im.height_px, 440);
  EXPECT_GT(im.metres_per_px, 0.0);
}

TEST(SonarNode, SameRunSameBytes) {
  const NodeRun a = run_host(1.0), b = run_host(1.0);
  ASSERT_EQ(a.raw.size(), b.raw.size());
  EXPECT_EQ(a.raw, b.raw);
}

TEST(SonarNode, NonFinitePoseGivesInvalidReturnsNotACrash) {
  const NodeRun r = run_host(1.0, 0.5);
  EXPECT_EQ(r.summary.status, "ended") << r.summary.reason;
  ASSERT_FALSE(r.ranges.empty());
  const sonar_ranges_t& last = r.ranges.back();
  EXPECT_EQ(last.vertical_altimeter_status, sonar_ranges_t::STATUS_INVALID);
  EXPECT_EQ(last.fls_status[0], sonar_ranges_t::STATUS_INVALID);
  EXPECT_DOUBLE_EQ(last.sss_starboard_m, 50.0);
}

TEST(SonarNode, RefusesMissingScenarioAndBadConfigDir) {
  auto node = sensors::make_sonar_node();
  EXPECT_THROW(node->configure({}), runtime::ConfigError);
  EXPECT_THROW(node->configure({{"scenario", kScenario}, {"config_dir", "/nonexistent"}}),
               runtime::ConfigError);
  EXPECT_THROW(node->configure({{"scenario", "/nonexistent.yaml"}}), runtime::ConfigError);
}
