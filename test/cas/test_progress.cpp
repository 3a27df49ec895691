// Progress monitor (progress.hpp, issue 14): orbits and stalls escalate, stage by stage; a
// long edge follow round a big islet that gets closer to its waypoint and a straight transit
// never do.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "auvsil/cas/cas.hpp"
#include "auvsil/cas/progress.hpp"
#include "synthetic.hpp"

namespace auvsil::cas {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDt = 0.1;  // the CAS's 10 Hz
constexpr double kU = 2.05;  // surge [m/s]

CasParams on() {
  CasParams p;
  p.progress_monitor = true;
  return p;
}

ProgressInput at(double t, double n, double e, double yaw, Mode mode, int wp = 0,
                 double wp_n = 800.0, double wp_e = 0.0) {
  ProgressInput in;
  in.t_s = t;
  in.north_m = n;
  in.east_m = e;
  in.yaw_unwrapped_rad = yaw;
  in.waypoint_index = wp;
  in.waypoint_north_m = wp_n;
  in.waypoint_east_m = wp_e;
  in.mode = mode;
  return in;
}

struct Escalation {
  double t_s;
  ProgressStage stage;
};

// An orbit in place: radius 33 m (the edge follower's 5 deg towards offset gives ~3.6 deg/s),
// centre 400 m short of the waypoint, edge_follow throughout.
std::vector<Escalation> orbit(ProgressMonitor& m, const CasParams& p, double t0, double t1,
                              int wp = 0) {
  std::vector<Escalation> out;
  const double radius = 33.0, w = kU / radius;
  for (double t = t0; t < t1; t += kDt) {
    const double a = w * t;  // heading = a (counter-clockwise seen from above: port turns)
    const double n = 400.0 + radius * std::sin(a), e = radius * (1.0 - std::cos(a));
    const ProgressStage s = m.update(at(t, n, e, a, Mode::kEdgeFollow, wp), p);
    if (s != ProgressStage::kNone) out.push_back({t, s});
  }
  return out;
}

TEST(ProgressMonitor, AnOrbitEscalatesStageByStage) {
  const CasParams p = on();
  ProgressMonitor m;
  const auto esc = orbit(m, p, 0.0, 400.0);
  ASSERT_EQ(esc.size(), 3u);
  EXPECT_EQ(esc[0].stage, ProgressStage::kOtherSide);
  EXPECT_EQ(esc[1].stage, ProgressStage::kSkipWaypoint);
  EXPECT_EQ(esc[2].stage, ProgressStage::kSafeHold);
  // 1.25 turns of 101 s each; the first loop's least distance counts as progress (it is
  // 33 m closer at most, under the 40 m gain), so each stage after 1.25 turns of its own.
  const double turn_s = 2.0 * kPi * 33.0 / kU;
  EXPECT_NEAR(esc[0].t_s, 1.25 * turn_s, 1.0);
  EXPECT_NEAR(esc[1].t_s - esc[0].t_s, 1.25 * turn_s, 1.0);
  EXPECT_NEAR(esc[2].t_s - esc[1].t_s, 1.25 * turn_s, 1.0);
  EXPECT_EQ(m.stage(), ProgressStage::kSafeHold);
  EXPECT_EQ(m.escalations(), 3);
  EXPECT_EQ(m.skipped_index(), 0);
  EXPECT_NE(m.reason().find("orbiting"), std::string::npos) << m.reason();
  EXPECT_NE(m.reason().find("stage 3"), std::string::npos) << m.reason();
  // Stage 3 is final: nothing more however long it goes on.
  EXPECT_TRUE(orbit(m, p, 400.0, 1500.0).empty());
}

TEST(ProgressMonitor, OffNeverEscalates) {
  ProgressMonitor m;
  EXPECT_TRUE(orbit(m, CasParams{}, 0.0, 2000.0).empty());
  EXPECT_EQ(m.stage(), ProgressStage::kNone);
}

TEST(ProgressMonitor, LongEdgeFollowRoundABigIsletDoesNotEscalate) {
  // Islet of radius 800 m centred 850 m ahead on the route, waypoint at 2,000 m behind it:
  // half way round at 20 m (2,576 m, 1,257 s, longer than the 1,200 s window), then on to it.
  const CasParams p = on();
  ProgressMonitor m;
  const double cn = 850.0, radius = 820.0, w = kU / radius;
  double t = 0.0, n = 0.0, e = 0.0, yaw = 0.0;
  int escalations = 0;
  for (; n < cn - radius; t += kDt, n += kU * kDt)  // transit up to the islet
    escalations += m.update(at(t, n, e, yaw, Mode::kTransit, 0, 2000.0), p) != ProgressStage::kNone;
  const double t_edge = t;
  for (double a = 0.0; a <= kPi; a += w * kDt, t += kDt) {
    // Round its east side: heading east at its south point, north abeam its centre, west at
    // its north point (the distance to the waypoint falls all the way, slowly at both ends).
    n = cn - radius * std::cos(a);
    e = radius * std::sin(a);
    yaw = kPi / 2.0 - a;
    escalations +=
        m.update(at(t, n, e, yaw, Mode::kEdgeFollow, 0, 2000.0), p) != ProgressStage::kNone;
  }
  EXPECT_GT(t - t_edge, p.progress_window_s);  // longer than the window, yet no stall
  EXPECT_LT(m.stall_s(), 200.0);               // slowest at the ends of the half circle
  EXPECT_LT(t - t_edge, p.progress_max_mode_time_s);
  for (n = cn + radius; n < 1999.0; t += kDt, n += kU * kDt)
    escalations +=
        m.update(at(t, n, 0.0, 0.0, Mode::kTransit, 0, 2000.0), p) != ProgressStage::kNone;
  EXPECT_EQ(escalations, 0);
  EXPECT_EQ(m.stage(), ProgressStage::kNone);
  EXPECT_EQ(m.escalations(), 0);
}

TEST(ProgressMonitor, StraightTransitNeverEscalates) {
  const CasParams p = on();
  ProgressMonitor m;
  for (double t = 0.0; t < 3000.0; t += kDt) {
    ASSERT_EQ(m.update(at(t, kU * t, 0.0, 0.0, Mode::kTransit, 0, 10000.0), p),
              ProgressStage::kNone);
    ASSERT_LT(m.stall_s(), 40.0 / kU + 0.2);
  }
  EXPECT_EQ(m.escalations(), 0);
}

TEST(ProgressMonitor, TheFirstNeutralGuidanceDoesNotFixTheLeg) {
  // gnc's first GUIDANCE is neutral (waypoint 0 with the leg at the origin): the leg is the
  // waypoint's place, so the real one restarts the watch and the transit counts as progress.
  const CasParams p = on();
  ProgressMonitor m;
  m.update(at(0.0, 0.0, 0.0, 0.0, Mode::kTransit, 0, 0.0, 0.0), p);
  for (double t = 0.1; t < 380.0; t += kDt)
    ASSERT_EQ(m.update(at(t, kU * t, 0.0, 0.0, Mode::kTransit, 0, 800.0), p), ProgressStage::kNone);
  EXPECT_LT(m.stall_s(), 40.0 / kU + 0.2);
  EXPECT_NEAR(m.best_distance_m(), 800.0 - kU * 379.9, 0.5);
}

TEST(ProgressMonitor, SidewaysAlongARidgeStallsAfterTheWindow) {
  // Edge following east along a ridge across the route, the waypoint north of it: the
  // distance grows, no orbit (no heading change): the window fires, then the mode time
  // does not double-count (the escalation starts a fresh episode).
  const CasParams p = on();
  ProgressMonitor m;
  std::vector<Escalation> esc;
  for (double t = 0.0; t < 2600.0; t += kDt) {
    const ProgressStage s =
        m.update(at(t, 380.0, kU * t, kPi / 2.0, Mode::kEdgeFollow, 0, 800.0), p);
    if (s != ProgressStage::kNone) esc.push_back({t, s});
  }
  ASSERT_EQ(esc.size(), 2u);
  EXPECT_NEAR(esc[0].t_s, p.progress_window_s, 0.11);
  EXPECT_EQ(esc[0].stage, ProgressStage::kOtherSide);
  EXPECT_NEAR(esc[1].t_s, 2.0 * p.progress_window_s, 0.21);
  EXPECT_EQ(esc[1].stage, ProgressStage::kSkipWaypoint);
  EXPECT_NE(m.reason().find("not 40 m closer"), std::string::npos) << m.reason();
}

TEST(ProgressMonitor, NotEdgeFollowingGoesStraightToTheSkip) {
  // Reflexive manoeuvres over and over in front of a wall (mode changes all the time, no
  // progress): no edge to swap sides on, so the first escalation is the skip.
  const CasParams p = on();
  ProgressMonitor m;
  ProgressStage first = ProgressStage::kNone;
  for (double t = 0.0; t < 2000.0 && first == ProgressStage::kNone; t += kDt) {
    const Mode mode = std::fmod(t, 60.0) < 40.0 ? Mode::kReflexive : Mode::kTransit;
    first = m.update(at(t, 300.0 + 10.0 * std::sin(t / 10.0), 0.0, 0.0, mode), p);
  }
  EXPECT_EQ(first, ProgressStage::kSkipWaypoint);
  EXPECT_EQ(m.skipped_index(), 0);
}

TEST(ProgressMonitor, AvoidanceModeTooLongEscalatesEvenWithProgress) {
  CasParams p = on();
  ProgressMonitor m;
  ProgressStage s = ProgressStage::kNone;
  double t = 0.0;
  for (; t < 2000.0 && s == ProgressStage::kNone; t += kDt)
    s = m.update(at(t, 0.5 * t, 0.0, 0.0, Mode::kDepthLimit, 0, 5000.0), p);
  EXPECT_EQ(s, ProgressStage::kSkipWaypoint);
  EXPECT_NEAR(t, p.progress_max_mode_time_s, 0.2);
  EXPECT_NE(m.reason().find("depth_limit for"), std::string::npos) << m.reason();
}

TEST(ProgressMonitor, ReachingAWaypointOrGettingCloserEndsTheEscalation) {
  const CasParams p = on();
  {  // stage 1, then the waypoint is reached (the leg changes without the monitor's skip)
    ProgressMonitor m;
    ASSERT_EQ(orbit(m, p, 0.0, 130.0).size(), 1u);
    EXPECT_EQ(m.stage(), ProgressStage::kOtherSide);
    m.update(at(130.0, 400.0, 0.0, 0.0, Mode::kTransit, 1, 1200.0), p);
    EXPECT_EQ(m.stage(), ProgressStage::kNone);
    EXPECT_NE(m.reason().find("waypoint 0 passed"), std::string::npos) << m.reason();
  }
  {  // stage 1, then 100 m closer
    ProgressMonitor m;
    ASSERT_EQ(orbit(m, p, 0.0, 130.0).size(), 1u);
    const double n0 = 400.0;
    for (double t = 130.0, n = n0; n < n0 + 160.0; t += kDt, n += kU * kDt)
      m.update(at(t, n, 0.0, 0.0, Mode::kTransit), p);
    EXPECT_EQ(m.stage(), ProgressStage::kNone);
    EXPECT_NE(m.reason().find("progress restored"), std::string::npos) << m.reason();
  }
}

TEST(ProgressMonitor, AfterItsOwnSkipTheNextLegMustShowProgress) {
  const CasParams p = on();
  ProgressMonitor m;
  ASSERT_EQ(orbit(m, p, 0.0, 260.0).size(), 2u);
  ASSERT_EQ(m.stage(), ProgressStage::kSkipWaypoint);
  // gnc skips waypoint 0; the vehicle goes on orbiting short of waypoint 1: stage 3.
  const auto esc = orbit(m, p, 260.0, 500.0, 1);
  ASSERT_EQ(esc.size(), 1u);
  EXPECT_EQ(esc[0].stage, ProgressStage::kSafeHold);
}

TEST(ProgressMonitor, PausedInAnInputFaultHold) {
  const CasParams p = on();
  ProgressMonitor m;
  for (double t = 0.0; t < 2000.0; t += kDt) {
    // standing still in safe_hold (sonar lost) except for 300 s: no stall counted there
    const Mode mode = t < 1700.0 ? Mode::kSafeHold : Mode::kTransit;
    ASSERT_EQ(m.update(at(t, 100.0, 0.0, 0.0, mode), p), ProgressStage::kNone) << t;
  }
  EXPECT_NEAR(m.stall_s(), 300.0, 0.2);
}

// ---- through CollisionAvoidance::step: the stages carried out ------------------------------

// A kinematic vehicle (synthetic.hpp) under the CAS, with a LOS guidance of its own: legs
// from (0, 0) to waypoint 0 at (800, 0), then to waypoint 1 at (800, 800).
struct Loop {
  CasParams p;
  CollisionAvoidance cas;
  test::Kinematic v;
  int wp = 0;
  bool obey_skip = true;  // false: a gnc that ignores the skip (to reach stage 3)
  std::vector<Escalation> esc;
  bool aborted = false;
  double abort_t_s = -1.0;
  double closest_to_wp1_m = 1e9;
  CasOutput out;

  static CasParams params() {
    CasParams p = on();
    p.edge_max_toward_offset_rad = 5.0 * kPi / 180.0;  // cas.yaml's
    return p;
  }
  Loop() : p(params()), cas(p) {
    v.s = test::level_state(16.0);  // 1 m below the 15 m depth limit: no room to climb
  }
  GuidanceInput guidance() const {
    const double pts[3][2] = {{0.0, 0.0}, {800.0, 0.0}, {800.0, 800.0}};
    GuidanceInput g = test::north_leg();
    g.waypoint_index = wp;
    g.n_waypoints = 2;
    g.leg_start_north_m = pts[wp][0];
    g.leg_start_east_m = pts[wp][1];
    g.leg_end_north_m = pts[wp + 1][0];
    g.leg_end_east_m = pts[wp + 1][1];
    const double dn = g.leg_end_north_m - g.leg_start_north_m;
    const double de = g.leg_end_east_m - g.leg_start_east_m, len = std::hypot(dn, de);
    const double rn = v.s.north_m - g.leg_start_north_m, re = v.s.east_m - g.leg_start_east_m;
    g.along_track_m = (rn * dn + re * de) / len;
    g.cross_track_m = (re * dn - rn * de) / len;  // positive to starboard of the leg
    g.distance_to_waypoint_m =
        std::hypot(g.leg_end_north_m - v.s.north_m, g.leg_end_east_m - v.s.east_m);
    const double chi = std::atan2(de, dn);
    g.yaw_ref_rad = chi - std::atan2(g.cross_track_m, 15.0);  // LOS 15 m ahead (6.1)
    return g;
  }
  void run(double t0, double t1, const test::Solid* breach_at_start = nullptr) {
    for (double t = t0; t < t1 && !aborted; t += kDt) {
      std::optional<SonarFrame> f = test::open_water_frame(test::us(t) - 50'000);
      if (breach_at_start && t < t0 + 0.05) f->fls[22] = {8.0, 1};  // breach ahead, no room
      const GuidanceInput g = guidance();
      out = cas.step(test::us(t), test::live(v.s, t), test::live(g, t), f);
      if (out.status.progress_escalations > static_cast<int>(esc.size()))
        esc.push_back({t, static_cast<ProgressStage>(out.status.progress_stage)});
      if (obey_skip && out.ref.skip_waypoint_index == wp && wp + 1 < 2) ++wp;
      aborted = out.ref.abort_mission;
      if (aborted) abort_t_s = t;
      ReflexiveCommand c;
      c.yaw_ref_rad = out.ref.yaw_ref_rad;
      c.vertical = out.ref.vertical == Vertical::kDepth ? Vertical::kDepth : Vertical::kPitch;
      c.pitch_ref_rad = out.ref.pitch_ref_rad;
      c.depth_ref_m = out.ref.depth_ref_m;
      v.s.u_mps = out.ref.speed_ref_mps;
      v.step(c, kDt);
      if (wp == 1)
        closest_to_wp1_m =
            std::min(closest_to_wp1_m, std::hypot(v.s.north_m - 800.0, v.s.east_m - 800.0));
    }
  }
};

const test::Solid kNothing = [](double, double, double) { return false; };

TEST(CasProgress, EdgeFollowWithNothingAlongsideSwapsSidesThenSkipsTheWaypoint) {
  Loop loop;
  loop.run(0.0, 1.0);
  loop.run(1.0, 1.1, &kNothing);  // a breach with no room to climb: edge following
  ASSERT_EQ(loop.out.status.mode, Mode::kEdgeFollow);
  // Nothing alongside: law 10.3.1 turns in towards the missing edge, round and round.
  loop.run(1.1, 700.0);
  ASSERT_GE(loop.esc.size(), 1u);
  EXPECT_EQ(loop.esc[0].stage, ProgressStage::kOtherSide);
  ASSERT_GE(loop.esc.size(), 2u);
  EXPECT_EQ(loop.esc[1].stage, ProgressStage::kSkipWaypoint);
  EXPECT_GT(loop.esc[1].t_s, loop.esc[0].t_s + 60.0);
  EXPECT_EQ(loop.out.status.skipped_waypoint, 0);
  EXPECT_EQ(loop.wp, 1);  // gnc moved on
  // On the next leg the vehicle makes progress: no stage 3, back to stage 0 on the way.
  loop.run(700.0, 1500.0);
  EXPECT_LT(loop.closest_to_wp1_m, 10.0);  // it got there
  EXPECT_EQ(loop.esc.size(), 2u);
  EXPECT_FALSE(loop.aborted);
  EXPECT_EQ(loop.out.status.progress_stage, 0);
  EXPECT_EQ(loop.out.status.mode, Mode::kTransit);
  EXPECT_NE(loop.out.status.progress_reason.find("progress restored"), std::string::npos)
      << loop.out.status.progress_reason;
}

TEST(CasProgress, TheSideIsSwappedAtStageOne) {
  Loop loop;
  loop.run(0.0, 1.0);
  loop.run(1.0, 1.1, &kNothing);
  ASSERT_EQ(loop.out.status.mode, Mode::kEdgeFollow);
  const Side before = loop.out.status.side;
  double t = 1.1;
  for (; t < 400.0 && loop.esc.empty(); t += kDt) loop.run(t, t + kDt);
  ASSERT_EQ(loop.esc.size(), 1u);
  EXPECT_EQ(loop.out.status.mode, Mode::kEdgeFollow);
  EXPECT_NE(loop.out.status.side, before);
  EXPECT_EQ(loop.out.status.progress_stage, 1);
  EXPECT_NE(loop.out.status.reason.find("other side"), std::string::npos) << loop.out.status.reason;
}

TEST(CasProgress, WithoutProgressAfterTheSkipItHoldsSafeThenAborts) {
  Loop loop;
  loop.obey_skip = false;  // the waypoint stays active: the orbit goes on
  loop.run(0.0, 1.0);
  loop.run(1.0, 1.1, &kNothing);
  loop.run(1.1, 1200.0);
  ASSERT_EQ(loop.esc.size(), 3u);
  EXPECT_EQ(loop.esc[2].stage, ProgressStage::kSafeHold);
  EXPECT_TRUE(loop.aborted);
  const CasOutput& o = loop.out;
  EXPECT_EQ(o.status.mode, Mode::kSafeHold);
  EXPECT_EQ(o.status.reaction, "mission_abort");
  EXPECT_EQ(o.ref.vertical, Vertical::kDepth);
  EXPECT_GE(o.ref.depth_ref_m, 15.0);  // never above the depth limit
  EXPECT_LE(o.ref.speed_ref_mps, loop.p.safe_speed_mps);
  EXPECT_DOUBLE_EQ(o.ref.pitch_ref_rad, 0.0);
  EXPECT_EQ(o.ref.priority, Priority::kPitchYaw);
  // The abort came progress_hold_abort_s after stage 3.
  EXPECT_NEAR(loop.abort_t_s - loop.esc[2].t_s, loop.p.progress_hold_abort_s, 0.11);
}

}  // namespace
}  // namespace auvsil::cas
