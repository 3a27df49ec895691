// The fault model shared by every node: checks, windows, clears, seeded draws.
#include "auvsil/faults/faults.hpp"

#include <cmath>

#include <gtest/gtest.h>

using namespace auvsil::faults;

namespace {
Fault fault(const std::string& target, Kind kind, double value = 0.0, double start_s = 1.0,
            double duration_s = 0.0) {
  Fault f;
  f.target = target;
  f.kind = kind;
  f.value = value;
  f.start_us = static_cast<int64_t>(start_s * 1e6);
  f.duration_s = duration_s;
  return f;
}
}  // namespace

TEST(FaultCheck, OwnersOfEveryTargetFamily) {
  EXPECT_EQ(owner_of("fls"), Owner::kSonar);
  EXPECT_EQ(owner_of("sss_starboard"), Owner::kSonar);
  EXPECT_EQ(owner_of("fin_port"), Owner::kPlant);
  EXPECT_EQ(owner_of("propeller"), Owner::kPlant);
  EXPECT_EQ(owner_of("nav_heading"), Owner::kGnc);
  EXPECT_EQ(owner_of("channel:STATE_EST@cas"), Owner::kRuntime);
  EXPECT_EQ(owner_of("node:sonar"), Owner::kRuntime);
  EXPECT_EQ(owner_of("radar"), Owner::kNone);
  EXPECT_EQ(owner_of("channel:"), Owner::kNone);
  EXPECT_EQ(owner_of("channel:A@"), Owner::kNone);
  EXPECT_EQ(owner_of("node:a b"), Owner::kNone);
  std::string ch, node;
  ASSERT_TRUE(parse_channel_target("channel:SONAR_RANGES@gnc", ch, node));
  EXPECT_EQ(ch, "SONAR_RANGES");
  EXPECT_EQ(node, "gnc");
}

TEST(FaultCheck, AcceptsWhatEachTargetCanDoAndNamesWhatIsWrong) {
  EXPECT_EQ(check(fault("fls", Kind::kSpurious, 12.0)), "");
  EXPECT_EQ(check(fault("fin_top", Kind::kRateLimit, 0.1)), "");
  EXPECT_EQ(check(fault("propeller", Kind::kScale, 0.5)), "");
  EXPECT_EQ(check(fault("nav", Kind::kFreeze)), "");
  EXPECT_EQ(check(fault("channel:A", Kind::kDelay, 3.0)), "");
  EXPECT_EQ(check(fault("node:cas", Kind::kSilent)), "");
  auto refused = [](const Fault& f, const std::string& word) {
    const std::string why = check(f);
    EXPECT_NE(why.find(word), std::string::npos) << "'" << why << "' lacks '" << word << "'";
  };
  refused(fault("radar", Kind::kDropout), "unknown");
  refused(fault("propeller", Kind::kRateLimit, 1.0), "does not apply");
  refused(fault("fls", Kind::kRateLimit, 1.0), "does not apply");
  refused(fault("nav", Kind::kBias, 1.0), "does not apply");
  refused(fault("node:cas", Kind::kDrop, 0.5), "does not apply");
  refused(fault("fin_top", Kind::kStuck, 2.0), "value 2 must be in");
  refused(fault("fls", Kind::kStuck, -1.0), "must be in [0, 1000] m");
  refused(fault("channel:A", Kind::kDrop, 1.5), "fraction");
  refused(fault("channel:A", Kind::kDelay, 2.5), "whole number");
  refused(fault("channel:A", Kind::kDelay, 0.0), "ticks");
  refused(fault("fls", Kind::kBias, NAN), "finite");
  refused(fault("fls", Kind::kDropout, 0.0, -1.0), "start time");
  refused(fault("fls", Kind::kDropout, 0.0, 1.0, -2.0), "duration_s");
  Fault beams = fault("vertical_altimeter", Kind::kDropout);
  beams.beam_first = beams.beam_last = 3;
  refused(beams, "fls only");
  Fault bad_range = fault("fls", Kind::kDropout);
  bad_range.beam_first = 10;
  bad_range.beam_last = 5;
  refused(bad_range, "beam_first <= beam_last");
  bad_range.beam_first = 40;
  bad_range.beam_last = 45;
  refused(bad_range, "<= 44");
}

TEST(FaultSchedule, WindowsAreHalfOpenAndClearsEndEarlierFaults) {
  Schedule s;
  s.add(fault("fls", Kind::kDropout, 0.0, 1.0, 2.0));
  s.add(fault("fls", Kind::kBias, 1.0, 2.5));  // until cleared
  s.add(fault("vertical_altimeter", Kind::kMaxRange, 0.0, 0.0));
  EXPECT_TRUE(s.active("fls", 999'999).empty());
  EXPECT_EQ(s.active("fls", 1'000'000).size(), 1u);
  EXPECT_EQ(s.active("fls", 2'600'000).size(), 2u);
  EXPECT_EQ(s.active("fls", 3'000'000).size(), 1u);  // [1 s, 3 s)
  s.add(fault("fls", Kind::kClear, 0.0, 4.0));
  EXPECT_EQ(s.active("fls", 3'999'999).size(), 1u);
  EXPECT_TRUE(s.active("fls", 4'000'000).empty());
  EXPECT_EQ(s.active("vertical_altimeter", 4'000'000).size(), 1u);  // another target: stays
  // A clear does not end a fault that starts after it.
  s.add(fault("fls", Kind::kScale, 2.0, 5.0));
  EXPECT_EQ(s.active("fls", 6'000'000).size(), 1u);
}

TEST(FaultDraws, SeededUniformAndNormalWithFnvKeys) {
  EXPECT_EQ(hash_string(""), 0xcbf29ce484222325ULL);  // FNV-1a 64 test vectors
  EXPECT_EQ(hash_string("a"), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(hash_string("foobar"), 0x85944171f73967e8ULL);
  EXPECT_EQ(uniform01(7, 1, 5), uniform01(7, 1, 5));
  EXPECT_NE(uniform01(7, 1, 5), uniform01(8, 1, 5));
  double sum = 0, sum2 = 0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    const double u = uniform01(3, 9, static_cast<uint64_t>(k));
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    const double g = standard_normal(3, 9, static_cast<uint64_t>(k));
    sum += g;
    sum2 += g * g;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.03);
  EXPECT_NEAR(sum2 / n, 1.0, 0.03);
}
