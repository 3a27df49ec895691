// Properties of the 6-DOF model: M symmetric positive definite, C(nu)
// skew-symmetric, energy conservation without damping/restoring/inputs, unit quaternion,
// the current carrying a vehicle, g(eta) and J(eta) against the thesis's Euler forms,
// actuator limits.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include <Eigen/Eigenvalues>

#include "auvsil/math/rotation.hpp"
#include "auvsil/plant/faults.hpp"
#include "auvsil/plant/plant.hpp"
#include "auvsil/vehicle/model.hpp"
#include "auvsil/vehicle/params_yaml.hpp"

using namespace auvsil::plant;
using namespace auvsil::vehicle;

namespace {
const std::string kVehicle = std::string(AUVSIL_SOURCE_DIR) + "/config/vehicle/hugin1000.yaml";
constexpr double kDeg = std::numbers::pi / 180.0;

const VehicleParams& params() {
  static const VehicleParams p = load_vehicle(kVehicle);
  return p;
}

Vector6d random_nu(std::mt19937& rng) {
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  Vector6d nu;
  nu << 2.0 + d(rng), d(rng), d(rng), d(rng), d(rng), d(rng);
  return nu;
}
}  // namespace

TEST(PlantModel, MassMatrixSymmetricPositiveDefinite) {
  const Matrix6d M = params().mass_matrix();
  EXPECT_LT((M - M.transpose()).norm(), 1e-12 * M.norm());
  const Eigen::SelfAdjointEigenSolver<Matrix6d> es(M);
  EXPECT_GT(es.eigenvalues().minCoeff(), 10.0);
  // Components: rigid body with m and the CG offset, added mass from the file.
  EXPECT_DOUBLE_EQ(M(0, 0), params().mass_kg - params().X_udot);
  EXPECT_DOUBLE_EQ(params().rigid_body_mass()(0, 4), params().mass_kg * params().r_g_m.z());
  EXPECT_DOUBLE_EQ(M(5, 1), -params().Y_rdot);
}

TEST(PlantModel, CoriolisSkewSymmetricAndMatchesForm) {
  std::mt19937 rng(3);
  const VehicleParams& p = params();
  for (int i = 0; i < 20; ++i) {
    const Vector6d nu = random_nu(rng);
    for (const Matrix6d& M : {p.rigid_body_mass(), p.added_mass(), p.mass_matrix()}) {
      const Matrix6d C = coriolis_matrix(M, nu);
      EXPECT_LT((C + C.transpose()).norm(), 1e-9 * (1.0 + C.norm()));
      EXPECT_NEAR(nu.dot(C * nu), 0.0, 1e-9 * (1.0 + C.norm()));
      EXPECT_LT((coriolis_force(M, nu) - C * nu).norm(), 1e-9 * (1.0 + C.norm()));
    }
    // C_RB(nu) nu against Fossen's explicit C_RB (eq. 3.2.6 as Fossen 2002 eq. 3.60 gives it;
    // C is not unique, C nu is), for a general CG and diagonal inertia.
    {
      VehicleParams g = p;
      g.r_g_m = {0.05, -0.02, 0.03};
      const double m = g.mass_kg, xg = 0.05, yg = -0.02, zg = 0.03;
      const double Ix = g.inertia_kgm2(0, 0), Iy = g.inertia_kgm2(1, 1), Iz = g.inertia_kgm2(2, 2);
      const double u = nu(0), v = nu(1), w = nu(2), pp = nu(3), q = nu(4), r = nu(5);
      Matrix6d F = Matrix6d::Zero();
      F.row(0) << 0, 0, 0, m * (yg * q + zg * r), -m * (xg * q - w), -m * (xg * r + v);
      F.row(1) << 0, 0, 0, -m * (yg * pp + w), m * (zg * r + xg * pp), -m * (yg * r - u);
      F.row(2) << 0, 0, 0, -m * (zg * pp - v), -m * (zg * q + u), m * (xg * pp + yg * q);
      F.row(3) << -m * (yg * q + zg * r), m * (yg * pp + w), m * (zg * pp - v), 0, Iz * r, -Iy * q;
      F.row(4) << m * (xg * q - w), -m * (zg * r + xg * pp), m * (zg * q + u), -Iz * r, 0, Ix * pp;
      F.row(5) << m * (xg * r + v), m * (yg * r - u), -m * (xg * pp + yg * q), Iy * q, -Ix * pp, 0;
      const Vector6d mine = coriolis_force(g.rigid_body_mass(), nu);
      EXPECT_LT((mine - F * nu).norm(), 1e-9 * (1.0 + (F * nu).norm()));
    }
    // C_A against eq. 3.2.7 with a_i, b_i of eq. 3.2.8 (a = -M_A nu in the thesis's signs).
    const Matrix6d Ca = coriolis_matrix(p.added_mass(), nu);
    const Vector6d ab = -(p.added_mass() * nu);  // [a1 a2 a3 b1 b2 b3]
    EXPECT_NEAR(Ca(0, 4), -ab(2), 1e-9);
    EXPECT_NEAR(Ca(0, 5), ab(1), 1e-9);
    EXPECT_NEAR(Ca(1, 3), ab(2), 1e-9);
    EXPECT_NEAR(Ca(4, 3), ab(5), 1e-9);
    EXPECT_NEAR(Ca(5, 4), ab(3), 1e-9);
  }
}

TEST(PlantModel, EnergyConservedWithoutDampingRestoringInputs) {
  ModelTerms terms;
  terms.damping = terms.restoring = terms.inputs = false;
  const VehicleModel model(params(), terms);
  Vector13d x = Vector13d::Zero();
  x(3) = 1.0;
  x.tail<6>() << 2.0, 0.3, -0.2, 0.1, 0.05, -0.08;
  const double e0 = model.kinetic_energy(x.tail<6>());
  StepInputs in;
  const double h = params().step_s;
  double worst = 0.0;
  for (int i = 0; i < static_cast<int>(100.0 / h); ++i) {
    model.rk4_step(x, in, h);
    worst = std::max(worst, std::abs(model.kinetic_energy(x.tail<6>()) - e0) / e0);
  }
  EXPECT_LT(worst, 1e-6);
  // The motion is not trivial: the velocity vector has turned.
  EXPECT_GT(std::abs(x(8) - 0.3) + std::abs(x(9) + 0.2), 0.01);
}

TEST(PlantModel, EnergyDecaysWithDamping) {
  ModelTerms terms;
  terms.restoring = terms.inputs = false;
  const VehicleModel model(params(), terms);
  Vector13d x = Vector13d::Zero();
  x(3) = 1.0;
  x.tail<6>() << 2.0, 0.3, -0.2, 0.1, 0.05, -0.08;
  const double e0 = model.kinetic_energy(x.tail<6>());
  for (int i = 0; i < 2000; ++i) model.rk4_step(x, {}, params().step_s);
  EXPECT_LT(model.kinetic_energy(x.tail<6>()), 0.9 * e0);
}

TEST(PlantModel, QuaternionStaysUnitThroughLoop) {
  Plant plant(params());
  PlantState s0 = make_state({0, 0, 100}, 0, 0, 0, (Vector6d() << 2.05, 0, 0, 0, 0, 0).finished());
  s0.propeller_rps = 2.65;
  plant.reset(s0);
  ActuatorCommand cmd;
  cmd.fin_rad = {0, 0, 12.5 * kDeg, 12.5 * kDeg};
  cmd.propeller_rps = 2.65;
  double max_pitch = 0.0;
  for (int i = 0; i < 6000; ++i) {  // 30 s: pitch passes 80 deg (thesis test 3)
    plant.step(cmd);
    EXPECT_NEAR(plant.state().q_nb.norm(), 1.0, 1e-12);
    max_pitch = std::max(max_pitch, plant.state().euler()(1));
  }
  EXPECT_GT(max_pitch, 80.0 * kDeg);
  for (double v : plant.state().nu) EXPECT_TRUE(std::isfinite(v));
}

TEST(PlantModel, ConstantCurrentCarriesVehicleAtRestInWater) {
  Plant plant(params());
  PlantState s = make_state({0, 0, 50}, 0, 0, 0.7, Vector6d::Zero());
  // At rest relative to the water: over-ground body velocity = R' V_c.
  const Eigen::Vector3d vc(0.4, -0.3, 0.0);
  s.nu.head<3>() = s.R_nb().transpose() * vc;
  s.current_ned_mps = vc;
  plant.reset(s);
  plant.set_mean_current(vc.x(), vc.y());
  plant.advance({}, 100.0);
  const Eigen::Vector3d expect = Eigen::Vector3d(0, 0, 50) + 100.0 * vc;
  EXPECT_LT((plant.state().pos_ned_m - expect).norm(), 1e-6);
  EXPECT_LT((plant.state().R_nb() * plant.state().nu.head<3>() - vc).norm(), 1e-9);
}

TEST(PlantModel, CurrentAcceleratesVehicleAtRestOverGround) {
  Plant plant(params());
  plant.reset(make_state({0, 0, 50}, 0, 0, 0.0, Vector6d::Zero()));
  plant.set_mean_current(0.0, 0.5);  // beam current
  plant.advance({}, 600.0);
  const Eigen::Vector3d v_ned = plant.state().R_nb() * plant.state().nu.head<3>();
  EXPECT_NEAR(v_ned.y(), 0.5, 0.08);  // cross-flow drag drags it along (quadratic: slow tail)
  EXPECT_GT(plant.state().pos_ned_m.y(), 150.0);
}

TEST(PlantModel, RestoringMatchesEulerForm) {
  const VehicleParams& p = params();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> a(-1.2, 1.2);
  VehicleParams q = p;
  q.r_g_m = {0.02, -0.01, 0.03};
  q.buoyancy_n = 1.01 * q.weight_n;
  for (int i = 0; i < 10; ++i) {
    const double phi = a(rng), th = a(rng), psi = a(rng);
    const Vector6d g = restoring_force(q, auvsil::math::rotation_body_to_ned(phi, th, psi));
    const double W = q.weight_n, B = q.buoyancy_n, xg = q.r_g_m.x(), yg = q.r_g_m.y(),
                 zg = q.r_g_m.z();
    Vector6d e;  // eq. 3.2.10 (x_b = y_b = z_b = 0)
    e << (W - B) * std::sin(th), -(W - B) * std::cos(th) * std::sin(phi),
        -(W - B) * std::cos(th) * std::cos(phi),
        -yg * W * std::cos(th) * std::cos(phi) + zg * W * std::cos(th) * std::sin(phi),
        zg * W * std::sin(th) + xg * W * std::cos(th) * std::cos(phi),
        -xg * W * std::cos(th) * std::sin(phi) - yg * W * std::sin(th);
    EXPECT_LT((g - e).norm(), 1e-9 * W);
  }
}

TEST(PlantModel, QuaternionKinematicsMatchEulerJ) {
  const VehicleModel model(params());
  Vector13d x = Vector13d::Zero();
  const double phi = 0.3, th = -0.4, psi = 2.0;
  const Eigen::Quaterniond q = auvsil::math::quaternion_from_euler(phi, th, psi);
  x(3) = q.w();
  x(4) = q.x();
  x(5) = q.y();
  x(6) = q.z();
  Vector6d nu;
  nu << 1.5, 0.2, -0.1, 0.05, -0.03, 0.08;
  x.tail<6>() = nu;
  const Vector13d dx = model.derivative(x, {});
  const Vector6d eta_dot = kinematics_euler(phi, th, psi) * nu;  // eq. 3.2.11
  EXPECT_LT((dx.head<3>() - eta_dot.head<3>()).norm(), 1e-12);
  // Euler rates from a small quaternion step.
  const double h = 1e-6;
  Eigen::Quaterniond q2(x(3) + h * dx(3), x(4) + h * dx(4), x(5) + h * dx(5), x(6) + h * dx(6));
  const Eigen::Vector3d e2 = auvsil::math::euler_from_rotation(q2.normalized().toRotationMatrix());
  const Eigen::Vector3d rates = (e2 - Eigen::Vector3d(phi, th, psi)) / h;
  EXPECT_LT((rates - eta_dot.tail<3>()).norm(), 1e-5);
}

TEST(PlantModel, FinLiftMatrixSigns) {
  const VehicleParams& p = params();
  const Matrix64d B = p.fin_lift_matrix();
  // Vertical fins: same sway force, same yaw moment (N = x F_y, x = -l_x), opposite roll.
  EXPECT_DOUBLE_EQ(B(1, 0), B(1, 1));
  EXPECT_DOUBLE_EQ(B(5, 0), B(5, 1));
  EXPECT_DOUBLE_EQ(B(5, 0), -p.fin_lx_m * p.Y_du2);
  EXPECT_DOUBLE_EQ(B(3, 0), -B(3, 1));
  // Horizontal fins: same heave force and pitch moment, opposite roll.
  EXPECT_DOUBLE_EQ(B(4, 2), B(4, 3));
  EXPECT_DOUBLE_EQ(B(3, 2), -B(3, 3));
  // All four at the same angle: no roll moment from the fins.
  EXPECT_NEAR(B.row(3).sum(), 0.0, 1e-12);
  // Fin drag (eq. 3.2.21) is a surge force only, quadratic in the angles.
  VehicleParams q = p;
  q.X_d2u2 = -5.0;
  const Vector6d t = fin_force(q, {0.1, 0.1, 0.0, 0.0}, 2.0);
  EXPECT_NEAR(t(0), -5.0 * 0.02 * 4.0, 1e-12);
  EXPECT_NEAR(t(5), B(5, 0) * 0.2 * 4.0, 1e-12);
}

TEST(PlantModel, PropellerThrustAndTorque) {
  VehicleParams p = params();
  p.T_nu = 3.0;
  p.Q_nu = 0.1;
  const Vector6d t = propeller_force(p, 2.0, 1.5);
  EXPECT_NEAR(t(0), p.T_nn * 4.0 - 3.0 * 2.0 * 1.5, 1e-12);  // eq. 3.2.15
  EXPECT_NEAR(t(3), p.Q_nn * 4.0 - 0.1 * 2.0 * 1.5, 1e-12);  // eq. 3.2.16
  EXPECT_EQ(t(1), 0.0);
  // Steady speed helpers are inverse of each other and match the nominal point.
  EXPECT_NEAR(speed_for_propeller_rps(params(), 2.65), 2.05, 0.01);
  EXPECT_NEAR(propeller_rps_for_speed(params(), speed_for_propeller_rps(params(), 3.1)), 3.1, 1e-9);
}

TEST(PlantModel, ServoSaturationAndRateLimit) {
  const VehicleParams& p = params();
  std::array<double, 4> d{0, 0, 0, 0};
  const std::array<double, 4> cmd{1.0, -1.0, 0.1, 0.0};
  int steps = 0;
  while (std::abs(d[0] - p.fin_max_rad) > 1e-12 && steps < 10000) {
    const auto n = servo_step(p, d, cmd, 0.005);
    EXPECT_LE(std::abs(n[0] - d[0]), p.fin_rate_limit_radps * 0.005 + 1e-15);
    d = n;
    ++steps;
  }
  EXPECT_NEAR(d[0], 12.5 * kDeg, 1e-12);
  EXPECT_NEAR(d[1], -12.5 * kDeg, 1e-12);
  EXPECT_NEAR(d[2], 0.1, 1e-12);
  EXPECT_NEAR(steps * 0.005, p.fin_max_rad / p.fin_rate_limit_radps, 0.006);
  // Propeller: rate limited, saturated at max.
  double n = 0.0;
  n = propeller_step(p, n, 100.0, 1.0);
  EXPECT_NEAR(n, p.propeller_rate_limit_rps2, 1e-12);
  for (int i = 0; i < 10000; ++i) n = propeller_step(p, n, 100.0, 1.0);
  EXPECT_NEAR(n, p.propeller_max_rps, 1e-12);
}

TEST(PlantModel, AdvanceCarriesRemainderAndIsDeterministic) {
  Plant a(params(), 7), b(params(), 7);
  PlantState s = make_state({0, 0, 10}, 0, 0, 0, (Vector6d() << 2.0, 0, 0, 0, 0, 0).finished());
  a.reset(s);
  b.reset(s);
  ActuatorCommand cmd;
  cmd.propeller_rps = 2.65;
  cmd.fin_rad = {0.1, 0.1, -0.05, -0.05};
  int na = 0;
  for (int i = 0; i < 100; ++i) na += a.advance(cmd, 0.02);
  for (int i = 0; i < 400; ++i) b.step(cmd);
  EXPECT_EQ(na, 400);
  EXPECT_EQ(a.state().pos_ned_m, b.state().pos_ned_m);
  EXPECT_NEAR(a.state().t_s, 2.0, 1e-9);
}

TEST(PlantModel, GaussMarkovCurrentSeededAndBounded) {
  VehicleParams p = params();
  p.current_time_constant_s = 60.0;
  p.current_sigma_mps = 0.1;
  auto run = [&](uint64_t seed) {
    Plant pl(p, seed);
    pl.reset(make_state({0, 0, 50}, 0, 0, 0, Vector6d::Zero()));
    pl.set_mean_current(0.2, 0.0);
    double sum = 0.0, sum2 = 0.0;
    const int n = 200000;
    for (int i = 0; i < n; ++i) {
      pl.step({});
      const double c = pl.state().current_ned_mps.x() - 0.2;
      sum += c;
      sum2 += c * c;
    }
    return std::make_pair(pl.state().current_ned_mps, std::sqrt(sum2 / n - (sum / n) * (sum / n)));
  };
  const auto a = run(11), b = run(11), c = run(12);
  EXPECT_EQ(a.first, b.first);
  EXPECT_NE(a.first, c.first);
  EXPECT_GT(a.second, 0.02);  // it does vary (1000 s = 17 time constants)
  EXPECT_LT(a.second, 0.2);
}

namespace {
auvsil::faults::Fault actuator_fault(const char* target, auvsil::faults::Kind kind, double value,
                                     double start_s, double duration_s = 0.0) {
  auvsil::faults::Fault f;
  f.target = target;
  f.kind = kind;
  f.value = value;
  f.start_us = static_cast<int64_t>(start_s * 1e6);
  f.duration_s = duration_s;
  f.seed = 7;
  EXPECT_EQ(auvsil::faults::check(f), "") << target;
  return f;
}
}  // namespace

TEST(PlantFaults, StuckDropoutScaleClearOverTheirWindows) {
  using auvsil::faults::Kind;
  auvsil::faults::Schedule sched;
  sched.add(actuator_fault("fin_top", Kind::kDropout, 0.0, 0.0));
  sched.add(actuator_fault("fin_port", Kind::kStuck, -0.1, 0.0, 10.0));
  sched.add(actuator_fault("propeller", Kind::kScale, 0.5, 0.0));
  ActuatorFaults f;
  PlantState s;
  s.fin_rad = {0.05, 0, 0, 0};
  ActuatorCommand cmd;
  cmd.fin_rad = {0.2, 0.2, 0.2, 0.2};
  cmd.propeller_rps = 2.0;
  auto out = f.filter(sched, 1'000'000, cmd, s, 0.02);
  EXPECT_DOUBLE_EQ(out.fin_rad[0], 0.05);  // holds where it is
  EXPECT_DOUBLE_EQ(out.fin_rad[1], 0.2);
  EXPECT_DOUBLE_EQ(out.fin_rad[2], -0.1);
  EXPECT_DOUBLE_EQ(out.propeller_rps, 1.0);
  EXPECT_EQ(f.active_mask(), 0b10101u);
  out = f.filter(sched, 9'999'999, cmd, s, 0.02);
  EXPECT_DOUBLE_EQ(out.fin_rad[2], -0.1);  // last microsecond of the window
  out = f.filter(sched, 10'000'000, cmd, s, 0.02);
  EXPECT_DOUBLE_EQ(out.fin_rad[2], 0.2);  // the window is [start, start + duration)
  auvsil::faults::Fault clear;
  clear.target = "fin_top";
  clear.kind = Kind::kClear;
  clear.start_us = 12'000'000;
  sched.add(clear);
  EXPECT_DOUBLE_EQ(f.filter(sched, 11'990'000, cmd, s, 0.02).fin_rad[0], 0.05);
  EXPECT_DOUBLE_EQ(f.filter(sched, 12'000'000, cmd, s, 0.02).fin_rad[0], 0.2);
  auvsil::faults::Schedule lost;
  lost.add(actuator_fault("propeller", Kind::kDropout, 0.0, 0.0));
  EXPECT_DOUBLE_EQ(f.filter(lost, 0, cmd, s, 0.02).propeller_rps, 0.0);
}

TEST(PlantFaults, NoiseActsSeededWithItsStandardDeviation) {
  auvsil::faults::Schedule sched;
  sched.add(actuator_fault("fin_bottom", auvsil::faults::Kind::kNoise, 0.05, 0.0));
  ActuatorFaults f, g;
  PlantState s;
  ActuatorCommand cmd;
  cmd.fin_rad = {0.1, 0.1, 0.1, 0.1};
  double sum = 0, sum2 = 0;
  const int n = 5000;
  for (int k = 0; k < n; ++k) {
    const int64_t t = k * 20'000;
    const double e = f.filter(sched, t, cmd, s, 0.02).fin_rad[1] - 0.1;
    EXPECT_DOUBLE_EQ(e + 0.1, g.filter(sched, t, cmd, s, 0.02).fin_rad[1]);  // reproducible
    EXPECT_DOUBLE_EQ(f.filter(sched, t, cmd, s, 0.02).fin_rad[0], 0.1);      // only its fin
    sum += e;
    sum2 += e * e;
  }
  EXPECT_NEAR(sum / n, 0.0, 4 * 0.05 / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.05, 0.003);
}

TEST(PlantFaults, RateLimitSlewsFromTheActualAngle) {
  auvsil::faults::Schedule sched;
  sched.add(actuator_fault("fin_starboard", auvsil::faults::Kind::kRateLimit, 0.2, 1.0, 2.0));
  ActuatorFaults f;
  PlantState s;
  s.fin_rad = {0, 0, 0, 0.02};
  ActuatorCommand cmd;
  cmd.fin_rad = {0.3, 0.3, 0.3, 0.3};
  EXPECT_DOUBLE_EQ(f.filter(sched, 900'000, cmd, s, 0.02).fin_rad[3], 0.3);  // before: free
  double c = 0.0;
  for (int k = 0; k < 50; ++k) c = f.filter(sched, 1'000'000 + k * 20'000, cmd, s, 0.02).fin_rad[3];
  EXPECT_NEAR(c, 0.02 + 50 * 0.2 * 0.02, 1e-12);  // 0.2 rad/s for 1 s from 0.02 rad
  for (int k = 50; k < 100; ++k)
    c = f.filter(sched, 1'000'000 + k * 20'000, cmd, s, 0.02).fin_rad[3];
  EXPECT_DOUBLE_EQ(c, 0.3);  // reaches the command inside the window, never past it
  EXPECT_DOUBLE_EQ(f.filter(sched, 3'000'000, cmd, s, 0.02).fin_rad[3], 0.3);
}

TEST(PlantLinearisation, MatchesThesisSection51) {
  const VehicleParams& p = params();
  const LinearisedRotation L = linearise_rotation(p, 2.0474);
  EXPECT_NEAR(L.mass(1, 1), p.inertia_kgm2(1, 1) - p.M_qdot, 1e-9);
  EXPECT_NEAR(L.damping(2, 2), -p.N_ur * 2.0474, 1e-9);
  EXPECT_NEAR(L.zg_w_nm, p.r_g_m.z() * p.weight_n, 1e-9);
  EXPECT_NEAR(L.A(1, 4), -L.zg_w_nm / L.mass(1, 1), 1e-12);  // eq. 5.1.8
  EXPECT_NEAR(L.A(3, 0), 1.0, 0.0);                          // eq. 5.1.10
  EXPECT_NEAR(L.B(2, 0), p.fin_lift_matrix()(5, 0) * 2.0474 * 2.0474 / L.mass(2, 2), 1e-12);
  EXPECT_NEAR(L.propeller_rps, 2.65, 0.02);
}

TEST(PlantLaunch, LaunchErrorIsSeededNormalPerAxisAndZeroWithoutSigma) {
  EXPECT_EQ(auvsil::plant::launch_error_m(0.0, 7), Eigen::Vector2d::Zero());
  EXPECT_EQ(auvsil::plant::launch_error_m(0.5, 7), auvsil::plant::launch_error_m(0.5, 7));
  EXPECT_NE(auvsil::plant::launch_error_m(0.5, 7), auvsil::plant::launch_error_m(0.5, 8));
  // Over many seeds: zero mean, sigma per axis, the axes uncorrelated.
  const int n = 4000;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero(), sq = Eigen::Vector2d::Zero();
  double cross = 0.0;
  for (int s = 1; s <= n; ++s) {
    const Eigen::Vector2d e = auvsil::plant::launch_error_m(0.5, static_cast<uint64_t>(s));
    sum += e;
    sq += e.cwiseAbs2();
    cross += e.x() * e.y();
  }
  for (int k = 0; k < 2; ++k) {
    EXPECT_NEAR(sum[k] / n, 0.0, 4.0 * 0.5 / std::sqrt(n));
    EXPECT_NEAR(std::sqrt(sq[k] / n), 0.5, 0.03);
  }
  EXPECT_NEAR(cross / n, 0.0, 4.0 * 0.25 / std::sqrt(n));
}
