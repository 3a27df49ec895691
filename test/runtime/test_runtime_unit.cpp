// Unit tests of the node runtime's pieces: rates, stamps, bus URLs, options,
// input buffering, config getters.
#include <cstdint>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "auvsil/config/scenario.hpp"
#include "auvsil/runtime/bus.hpp"
#include "auvsil/runtime/cli.hpp"
#include "auvsil/runtime/decode.hpp"
#include "auvsil/runtime/lockstep.hpp"
#include "auvsil/sonar_image_t.hpp"
#include "auvsil/test_value_t.hpp"

using namespace auvsil::runtime;

TEST(Rates, PeriodTicksDividesBaseRate) {
  EXPECT_EQ(period_ticks(50.0, 20000, "x"), 1);
  EXPECT_EQ(period_ticks(10.0, 20000, "x"), 5);
  EXPECT_EQ(period_ticks(5.0, 20000, "x"), 10);
  EXPECT_THROW(period_ticks(30.0, 20000, "x"), ConfigError);   // 50/30 not whole
  EXPECT_THROW(period_ticks(100.0, 20000, "x"), ConfigError);  // faster than the tick
  EXPECT_THROW(period_ticks(0.0, 20000, "x"), ConfigError);
  EXPECT_THROW(period_ticks(std::nan(""), 20000, "x"), ConfigError);
}

TEST(Rates, ExpectedStampIsLatestPublisherTickBeforeK) {
  // Publisher every tick: at tick k the latest earlier stamp is k-1.
  EXPECT_EQ(expected_stamp_us(0, 1, 20000), -1);
  EXPECT_EQ(expected_stamp_us(1, 1, 20000), 0);
  EXPECT_EQ(expected_stamp_us(7, 1, 20000), 6 * 20000);
  // Publisher every 5th tick (10 Hz): ticks 0, 5, 10, ...
  EXPECT_EQ(expected_stamp_us(5, 5, 20000), 0);  // its tick-5 message is not earlier
  EXPECT_EQ(expected_stamp_us(6, 5, 20000), 5 * 20000);
  EXPECT_EQ(expected_stamp_us(10, 5, 20000), 5 * 20000);
  EXPECT_EQ(expected_stamp_us(11, 5, 20000), 10 * 20000);
}

TEST(Bus, RefusesTtlAboveZeroAndNonMulticast) {
  EXPECT_NO_THROW(check_bus_url("udpm://239.255.76.3:7667?ttl=0"));
  EXPECT_NO_THROW(check_bus_url("memq://"));
  EXPECT_THROW(check_bus_url("udpm://239.255.76.3:7667?ttl=1"), ConfigError);
  EXPECT_THROW(check_bus_url("udpm://239.255.76.3:7667"), ConfigError);
  EXPECT_THROW(check_bus_url("udpm://10.0.0.1:7667?ttl=0"), ConfigError);
  EXPECT_THROW(check_bus_url("tcpq://localhost:7700"), ConfigError);
  for (int i = 0; i < 20; ++i) EXPECT_NO_THROW(check_bus_url(random_bus_url()));
}

TEST(Bus, EveryTtlCountsAndAllowTtlLetsItThroughWithAWarning) {
  // liblcm takes the last ttl=, so a ttl=0 in front of another is no excuse.
  EXPECT_THROW(check_bus_url("udpm://239.255.76.3:7667?ttl=0&ttl=3"), ConfigError);
  EXPECT_THROW(check_bus_url("udpm://239.255.76.3:7667?ttl=3&ttl=0"), ConfigError);
  EXPECT_THROW(check_bus_url("udpm://239.255.76.3:7667?recv_buf_size=9&ttl=1"), ConfigError);
  EXPECT_THROW(check_bus_url("udpm://239.255.76.3:7667?ttl=", true), ConfigError);
  EXPECT_THROW(check_bus_url("udpm://239.255.76.3:7667?ttl=-1", true), ConfigError);
  EXPECT_THROW(check_bus_url("udpm://239.255.76.3:7667?ttl=0x1", true), ConfigError);
  EXPECT_THROW(check_bus_url("udpm://239.255.76.3:7667?ttl=256", true), ConfigError);
  EXPECT_THROW(check_bus_url("udpm://239.255.376.3:7667?ttl=0"), ConfigError);
  EXPECT_THROW(check_bus_url("udpm://239.255.76.3:70000?ttl=0"), ConfigError);
  EXPECT_EQ(check_bus_url("udpm://239.255.76.3:7667?recv_buf_size=9&ttl=0"), 0);
  EXPECT_EQ(check_bus_url("udpm://239.255.76.3:7667?ttl=0&ttl=3", true), 3);
  EXPECT_EQ(check_bus_url("udpm://239.255.76.3:7667?ttl=1", true), 1);
  EXPECT_EQ(check_bus_url("memq://", true), 0);
  try {
    check_bus_url("udpm://239.255.76.3:7667?ttl=1");
    ADD_FAILURE() << "ttl=1 accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("--allow-ttl"), std::string::npos) << e.what();
  }
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(accept_bus_url("prog", "udpm://239.255.76.3:7667?ttl=2", true), 2);
  const std::string warned = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(warned.find("prog: warning"), std::string::npos) << warned;
  EXPECT_NE(warned.find("ttl=2"), std::string::npos) << warned;
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(accept_bus_url("prog", "udpm://239.255.76.3:7667?ttl=0", true), 0);
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  EXPECT_THROW(accept_bus_url("prog", "udpm://239.255.76.3:7667?ttl=2", false), ConfigError);
  // The control bus of an accepted URL keeps its query.
  EXPECT_EQ(control_url("udpm://239.255.76.3:7666?ttl=1"), "udpm://239.255.76.3:7667?ttl=1");
}

namespace {
template <class T>
std::vector<uint8_t> encoded(const T& msg) {
  std::vector<uint8_t> b(static_cast<size_t>(msg.getEncodedSize()));
  msg.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}
void put_be32(std::vector<uint8_t>& b, size_t at, int32_t v) {
  for (int i = 0; i < 4; ++i)
    b[at + i] = static_cast<uint8_t>(static_cast<uint32_t>(v) >> (24 - 8 * i));
}
}  // namespace

TEST(Decode, DamagedLengthsAreRefusedWithoutThrowing) {
  auvsil::sim_clock_t c{};
  c.reason = "mission complete";
  const auto good = encoded(c);
  auvsil::sim_clock_t out;
  EXPECT_TRUE(safe_decode(good.data(), static_cast<int>(good.size()), out));
  EXPECT_EQ(out.reason, "mission complete");
  // The reason's length field follows hash, utime, tick, tick_period_us, mode and command.
  const size_t at = 8 + 8 + 8 + 8 + 1 + 1;
  for (int32_t len : {-1, -1000, 0, 0x7fffffff, 1 << 30, INT32_MIN}) {
    auto bad = good;
    put_be32(bad, at, len);
    bool ok = true;
    EXPECT_NO_THROW(ok = safe_decode(bad.data(), static_cast<int>(bad.size()), out)) << len;
    EXPECT_FALSE(ok) << "string length " << len;
  }
  auto longer = good;  // trailing bytes: not exactly one message
  longer.push_back(0);
  EXPECT_FALSE(safe_decode(longer.data(), static_cast<int>(longer.size()), out));
  EXPECT_FALSE(safe_decode(good.data(), static_cast<int>(good.size()) - 1, out));
  EXPECT_FALSE(safe_decode(good.data(), 4, out));
  // Another type's bytes (fingerprint) are refused.
  auvsil::test_value_t v{};
  const auto other = encoded(v);
  EXPECT_FALSE(safe_decode(other.data(), static_cast<int>(other.size()), out));
  // lcm-gen's string decoders assign length - 1 characters after checking the length only
  // against the bytes left: a length of 0 or below threw, and INT32_MIN overflowed (undefined
  // behaviour, found by fuzzing). The build hardens them (lcmtypes/harden_cpp.cmake): such a
  // length is a malformed message, -1, without an exception.
  for (int32_t len : {0, -1, INT32_MIN}) {
    auto zero = good;
    put_be32(zero, at, len);
    int rc = 0;
    EXPECT_NO_THROW(rc = out.decode(zero.data(), 0, static_cast<int>(zero.size()))) << len;
    EXPECT_EQ(rc, -1) << len;
  }
  // A negative length of a primitive array (sonar_image_t.data) still throws in lcm-gen's
  // decoder: safe_decode turns it into a refusal.
  auvsil::sonar_image_t image{};
  image.encoding = "png";
  image.data.assign(10, 7);
  image.n_bytes = 10;
  auto ib = encoded(image);
  put_be32(ib, ib.size() - 10 - 4, -7);  // n_bytes
  auvsil::sonar_image_t iout;
  EXPECT_ANY_THROW(iout.decode(ib.data(), 0, static_cast<int>(ib.size())));
  bool ok = true;
  EXPECT_NO_THROW(ok = safe_decode(ib.data(), static_cast<int>(ib.size()), iout));
  EXPECT_FALSE(ok);
  // A negative count of a string array (sim_silent_t.n_channels): refused as well.
  auvsil::sim_silent_t silent{};
  silent.node = "gnc";
  silent.channels = {"STATE_EST"};
  silent.n_channels = 1;
  auto sb = encoded(silent);
  const size_t n_at = 8 + 8 + 4 + silent.node.size() + 1;
  sb[n_at] = 0xff;
  sb[n_at + 1] = 0xff;  // n_channels = -1
  auvsil::sim_silent_t sout;
  ok = true;
  EXPECT_NO_THROW(ok = safe_decode(sb.data(), static_cast<int>(sb.size()), sout));
  EXPECT_FALSE(ok);
}

TEST(Cli, ParsesAndRefusesBadArguments) {
  std::vector<OptionSpec> specs = {{"rate", "HZ", ""}, {"help", "", ""}};
  auto parse = [&](std::vector<std::string> words) {
    std::vector<char*> argv{const_cast<char*>("prog")};
    for (auto& w : words) argv.push_back(w.data());
    return parse_args(static_cast<int>(argv.size()), argv.data(), specs);
  };
  auto a = parse({"--rate", "10", "--help"});
  EXPECT_EQ(a.at("rate"), "10");
  EXPECT_TRUE(arg_flag(a, "help"));
  EXPECT_EQ(parse({"--rate=5"}).at("rate"), "5");
  EXPECT_THROW(parse({"--bogus", "1"}), ConfigError);
  EXPECT_THROW(parse({"--rate"}), ConfigError);
  EXPECT_THROW(parse({"stray"}), ConfigError);
  EXPECT_THROW(parse({"--rate", "1", "--rate", "2"}), ConfigError);
  EXPECT_THROW(arg_number({{"rate", "abc"}}, "rate", 0, 0, 100), ConfigError);
  EXPECT_THROW(arg_number({{"rate", "1e9"}}, "rate", 0, 0, 100), ConfigError);
  EXPECT_THROW(arg_number({{"rate", "nan"}}, "rate", 0, 0, 100), ConfigError);
  EXPECT_DOUBLE_EQ(arg_number({{"rate", "2.5"}}, "rate", 0, 0, 100), 2.5);
}

namespace {
lcm::ReceiveBuffer buffer_of(auvsil::test_value_t& m, std::vector<uint8_t>& bytes) {
  bytes.resize(m.getEncodedSize());
  m.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  lcm::ReceiveBuffer rb{};
  rb.data = bytes.data();
  rb.data_size = static_cast<uint32_t>(bytes.size());
  return rb;
}
}  // namespace

TEST(Input, ReleasesOnlyMessagesStampedBeforeTheTick) {
  Input<auvsil::test_value_t> in;
  std::vector<uint8_t> bytes;
  for (int64_t t : {0, 20000, 40000}) {
    auvsil::test_value_t m;
    m.utime = t;
    m.value = t / 1000;
    auto rb = buffer_of(m, bytes);
    in.receive(&rb);
  }
  EXPECT_FALSE(in.has());
  EXPECT_TRUE(in.advance_to(40000, 20000));  // tick 2 expects the tick-1 stamp
  EXPECT_EQ(in.latest().value, 20);          // the tick-2 message stays hidden
  EXPECT_EQ(in.fresh().size(), 2u);
  in.clear_fresh();
  EXPECT_FALSE(in.advance_to(40000, 40000));  // waiting for a stamp not yet released
  EXPECT_TRUE(in.advance_to(60000, 40000));
  EXPECT_EQ(in.latest().value, 40);
  // A corrupt message is counted, not delivered.
  uint8_t junk[5] = {1, 2, 3, 4, 5};
  lcm::ReceiveBuffer rb{};
  rb.data = junk;
  rb.data_size = 5;
  in.receive(&rb);
  EXPECT_EQ(in.decode_errors, 1u);
}

TEST(ConfigYaml, NamesFileKeyAndRange) {
  const std::string path = ::testing::TempDir() + "/config_yaml_bad.yaml";
  std::ofstream(path) << "a: 5\nb: .nan\nc: [1, 2]\nd: word\n";
  auto n = auvsil::config::Node::load_file(path);
  EXPECT_DOUBLE_EQ(n.number("a", 0, 10), 5.0);
  try {
    n.number("a", 0, 1);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("key a"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("[0, 1]"), std::string::npos);
  }
  EXPECT_THROW(n.number("b", -1e9, 1e9), ConfigError);  // NaN refused
  EXPECT_THROW(n.number("d", 0, 1), ConfigError);
  EXPECT_THROW(n.number("missing", 0, 1), ConfigError);
  EXPECT_THROW(n.numbers("c", 3, 0, 10), ConfigError);
  EXPECT_THROW(n.choice("d", {"x", "y"}), ConfigError);
  EXPECT_THROW(n.only_keys({"a", "b", "c"}), ConfigError);
  std::ofstream(path) << "a: [unclosed\n";
  EXPECT_THROW(auvsil::config::Node::load_file(path), ConfigError);
}

TEST(Scenario, LoadsAndValidates) {
  const std::string dir = ::testing::TempDir();
  std::ofstream(dir + "/flat.asc") << "ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 10\n"
                                   << "-50 -50\n-50 -50\n";
  const std::string good = dir + "/scenario_good.yaml";
  std::ofstream(good)
      << "name: t\nterrain: {bottom: flat.asc}\n"
      << "start: {north_m: 0, east_m: 0, depth_m: 20, heading_deg: 90, speed_mps: 2}\n"
      << "waypoints: [{north_m: 100, east_m: 0, altitude_m: 20}]\n"
      << "cas: {critical_distance_m: 8}\nseed: 7\n";
  auto s = auvsil::config::load_scenario(good);
  EXPECT_EQ(s.name, "t");
  EXPECT_NEAR(s.start.heading_rad, M_PI / 2, 1e-12);
  EXPECT_TRUE(s.cas.enabled);
  EXPECT_EQ(s.seed, 7u);
  EXPECT_EQ(s.terrain.bottom_path,
            (std::filesystem::path(dir) / "flat.asc").lexically_normal().string());
  const std::string bad = dir + "/scenario_bad.yaml";
  std::ofstream(bad)
      << "name: t\nterrain: {bottom: nothere.asc}\nstart: {north_m: 0, east_m: 0, depth_m: 20}\n"
      << "waypoints: [{north_m: 1, east_m: 0, altitude_m: 20}]\n";
  EXPECT_THROW(auvsil::config::load_scenario(bad), ConfigError);
  std::ofstream(bad)
      << "name: t\nterrain: {bottom: flat.asc}\nstart: {north_m: 0, east_m: 0, depth_m: -5}\n"
      << "waypoints: [{north_m: 1, east_m: 0, altitude_m: 20}]\n";
  EXPECT_THROW(auvsil::config::load_scenario(bad), ConfigError);
  std::ofstream(bad)
      << "name: t\nterrain: {bottom: flat.asc}\nstart: {north_m: 0, east_m: 0, depth_m: 5}\n"
      << "waypoints: [{north_m: 1, east_m: 0, altitude_m: 20}]\ncas: {critcal_distance_m: 3}\n";
  EXPECT_THROW(auvsil::config::load_scenario(bad), ConfigError);
  // A resolved geographic scenario keeps its origin (metres only for the nodes); an unresolved
  // lat_deg/lon_deg is refused with how to resolve it (docs/charts.md).
  std::ofstream(bad) << "name: t\norigin: {lat_deg: 60, lon_deg: 5}\nterrain: {bottom: flat.asc}\n"
                     << "start: {north_m: 0, east_m: 0, depth_m: 5}\n"
                     << "waypoints: [{north_m: 1, east_m: 0, altitude_m: 20}]\n";
  EXPECT_DOUBLE_EQ(auvsil::config::load_scenario(bad).waypoints.at(0).north_m, 1.0);
  std::ofstream(bad) << "name: t\norigin: {lat_deg: 60, lon_deg: 5}\nterrain: {bottom: flat.asc}\n"
                     << "start: {north_m: 0, east_m: 0, depth_m: 5}\n"
                     << "waypoints: [{lat_deg: 60.001, lon_deg: 5, altitude_m: 20}]\n";
  try {
    auvsil::config::load_scenario(bad);
    ADD_FAILURE() << "an unresolved lat_deg was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("lat_deg"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("auvsil.scenario resolve"), std::string::npos) << e.what();
  }
}
