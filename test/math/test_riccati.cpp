// CARE / LQR / Lyapunov / pole placement against analytic solutions.
#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include "auvsil/math/riccati.hpp"

using namespace auvsil::math;
using Eigen::MatrixXd;

namespace {
MatrixXd m1(double v) {
  return MatrixXd::Constant(1, 1, v);
}
}  // namespace

TEST(Care, ScalarMatchesClosedForm) {
  // a p + p a - p^2 b^2 / r + q = 0  =>  p = r (a + sqrt(a^2 + b^2 q / r)) / b^2
  for (double a : {-2.0, -0.1, 0.0, 0.5, 3.0}) {
    for (double b : {0.3, 1.0, 2.5}) {
      const double q = 4.0, r = 0.7;
      const MatrixXd P = solve_care(m1(a), m1(b), m1(q), m1(r));
      const double expect = r * (a + std::sqrt(a * a + b * b * q / r)) / (b * b);
      EXPECT_NEAR(P(0, 0), expect, 1e-9 * std::max(1.0, expect)) << "a=" << a << " b=" << b;
    }
  }
}

TEST(Care, DoubleIntegratorGain) {
  // x1' = x2, x2' = u, Q = diag(q1, q2), R = r:
  // K = [sqrt(q1/r), sqrt(q2/r + 2 sqrt(q1/r))]
  MatrixXd A(2, 2), B(2, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  const double q1 = 9.0, q2 = 2.0, r = 0.5;
  const auto res = lqr(A, B, Eigen::Vector2d(q1, q2).asDiagonal().toDenseMatrix(), m1(r));
  EXPECT_NEAR(res.K(0, 0), std::sqrt(q1 / r), 1e-9);
  EXPECT_NEAR(res.K(0, 1), std::sqrt(q2 / r + 2.0 * std::sqrt(q1 / r)), 1e-9);
  for (int i = 0; i < 2; ++i) EXPECT_LT(res.closed_loop_poles(i).real(), 0.0);
  // P(0,0) = sqrt(q1 r) * K(0,1) ... check the equation instead of another form.
  EXPECT_LT(care_residual(A, B, Eigen::Vector2d(q1, q2).asDiagonal().toDenseMatrix(), m1(r), res.P),
            1e-9);
}

TEST(Care, RandomMultiInputSystemsSatisfyTheEquation) {
  std::mt19937 rng(7);
  std::normal_distribution<double> nd(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 2 + trial % 6, m = 1 + trial % 3;
    MatrixXd A(n, n), B(n, m), L(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) A(i, j) = nd(rng), L(i, j) = nd(rng);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < m; ++j) B(i, j) = nd(rng);
    const MatrixXd Q = L * L.transpose() + 0.1 * MatrixXd::Identity(n, n);
    const MatrixXd R = MatrixXd::Identity(m, m) * (0.5 + trial * 0.1);
    const auto res = lqr(A, B, Q, R);
    EXPECT_LT(care_residual(A, B, Q, R, res.P), 1e-8 * std::max(1.0, res.P.norm()));
    EXPECT_LT((res.P - res.P.transpose()).norm(), 1e-9 * res.P.norm());
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<MatrixXd>(res.P).eigenvalues().minCoeff(), 0.0);
    for (int i = 0; i < n; ++i) EXPECT_LT(res.closed_loop_poles(i).real(), 0.0);
  }
}

TEST(Care, DecoupledAutopilotModelMatchesPerAxisSolutions) {
  // Block-diagonal (roll, pitch, yaw) like thesis eq. 5.1.11: the CARE splits per axis.
  // Axis: [rate; angle], rate' = -d rate - k angle + u / I.
  MatrixXd A = MatrixXd::Zero(6, 6), B = MatrixXd::Zero(6, 3);
  const double d[3] = {0.8, 1.2, 0.6}, k[3] = {0.5, 0.3, 0.0}, I[3] = {40.0, 900.0, 900.0};
  for (int i = 0; i < 3; ++i) {
    A(i, i) = -d[i];
    A(i, 3 + i) = -k[i];
    A(3 + i, i) = 1.0;
    B(i, i) = 1.0 / I[i];
  }
  Eigen::VectorXd qd(6);
  qd << 1, 2, 3, 100, 50, 60;
  const MatrixXd Q = qd.asDiagonal(), R = Eigen::Vector3d(1e-4, 2e-5, 3e-5).asDiagonal();
  const auto full = lqr(A, B, Q, R);
  for (int i = 0; i < 3; ++i) {
    MatrixXd a(2, 2), b(2, 1), q(2, 2);
    a << -d[i], -k[i], 1, 0;
    b << 1.0 / I[i], 0;
    q << qd(i), 0, 0, qd(3 + i);
    const auto ax = lqr(a, b, q, m1(R(i, i)));
    EXPECT_NEAR(full.K(i, i), ax.K(0, 0), 1e-6 * std::abs(ax.K(0, 0)));
    EXPECT_NEAR(full.K(i, 3 + i), ax.K(0, 1), 1e-6 * std::abs(ax.K(0, 1)));
    for (int j = 0; j < 3; ++j) {
      if (j != i) {
        EXPECT_NEAR(full.K(i, 3 + j), 0.0, 1e-6 * std::abs(ax.K(0, 1)));
      }
    }
  }
}

TEST(Care, RejectsBadProblems) {
  MatrixXd A(2, 2), B(2, 1);
  A << 1, 0, 0, -1;  // unstable mode not reachable
  B << 0, 1;
  EXPECT_THROW(solve_care(A, B, MatrixXd::Identity(2, 2), m1(1.0)), DesignError);
  EXPECT_THROW(solve_care(m1(1.0), m1(1.0), m1(1.0), m1(-1.0)), DesignError);  // R < 0
  EXPECT_THROW(solve_care(m1(1.0), m1(1.0), m1(-1.0), m1(1.0)), DesignError);  // Q < 0
  EXPECT_THROW(solve_care(A, MatrixXd::Ones(3, 1), MatrixXd::Identity(2, 2), m1(1.0)), DesignError);
  EXPECT_THROW(solve_care(m1(NAN), m1(1.0), m1(1.0), m1(1.0)), DesignError);
}

TEST(Lyapunov, SolvesTheEquation) {
  MatrixXd A(3, 3);
  A << -1, 2, 0, -3, -4, 1, 0, 0, -2;
  const MatrixXd Q = Eigen::Vector3d(1, 2, 3).asDiagonal();
  const MatrixXd X = solve_lyapunov(A, Q);
  EXPECT_LT((A.transpose() * X + X * A + Q).norm(), 1e-10);
  EXPECT_NEAR(solve_lyapunov(m1(-0.5), m1(2.0))(0, 0), 2.0, 1e-12);  // 2 a x + q = 0
}

TEST(PolePlacement, DoubleIntegrator) {
  MatrixXd A(2, 2);
  A << 0, 1, 0, 0;
  const Eigen::Vector2d b(0, 1);
  // s^2 + k2 s + k1 = (s+1)(s+2)  =>  k = [2 3]
  const auto k = place_poles(A, b, {{-1, 0}, {-2, 0}});
  EXPECT_NEAR(k(0), 2.0, 1e-12);
  EXPECT_NEAR(k(1), 3.0, 1e-12);
}

TEST(PolePlacement, ThirdOrderWithComplexPairPlacesEigenvalues) {
  MatrixXd A(3, 3);
  A << 0, 2.0, 0, 0, 0, 1, 0, -0.4, -1.1;  // bottom-follower model form (eq. 7.1.7)
  const Eigen::Vector3d b(0, 0, 0.4);
  std::vector<std::complex<double>> poles = second_order_poles(0.1, 0.8);
  poles.push_back(std::complex<double>(-0.9, 0.0));
  const auto k = place_poles(A, b, poles);
  Eigen::VectorXcd ev = (A - b * k).eigenvalues();
  for (const auto& p : poles) {
    double best = 1e9;
    for (int i = 0; i < 3; ++i) best = std::min(best, std::abs(ev(i) - std::complex<double>(p)));
    EXPECT_LT(best, 1e-8);
  }
}

TEST(PolePlacement, RejectsUncontrollableAndUnpairedPoles) {
  MatrixXd A(2, 2);
  A << -1, 0, 0, -2;
  EXPECT_THROW(place_poles(A, Eigen::Vector2d(1, 0), {{-1, 0}, {-3, 0}}), DesignError);
  MatrixXd A2(2, 2);
  A2 << 0, 1, 0, 0;
  EXPECT_THROW(place_poles(A2, Eigen::Vector2d(0, 1), {{-1, 1}, {-1, 2}}), DesignError);
  EXPECT_THROW(place_poles(A2, Eigen::Vector2d(0, 1), {{-1, 0}}), DesignError);
}

TEST(PolePlacement, SecondOrderPoles) {
  const auto p = second_order_poles(2.0, 0.5);
  EXPECT_NEAR(p[0].real(), -1.0, 1e-12);
  EXPECT_NEAR(std::abs(p[0]), 2.0, 1e-12);
  const auto c = characteristic_polynomial(p);
  EXPECT_NEAR(c(0), 4.0, 1e-12);  // omega^2
  EXPECT_NEAR(c(1), 2.0, 1e-12);  // 2 zeta omega
  const auto r = second_order_poles(1.0, 2.0);
  EXPECT_NEAR(r[0].real() * r[1].real(), 1.0, 1e-12);
  EXPECT_NEAR(r[0].imag(), 0.0, 0.0);
}
