// Continuous-time algebraic Riccati equation, LQR gains, Lyapunov equations
// and single-input pole placement (Ackermann), for the autopilot and bottom
// follower designs of thesis chapters 5 and 7 (the Matlab lqr() and place()
// the thesis used, written out in Eigen).
#pragma once

#include <complex>
#include <stdexcept>
#include <vector>

#include <Eigen/Core>

namespace auvsil::math {

// A design problem that has no solution (not stabilisable, R not positive
// definite, dimensions that do not match, uncontrollable pair ...).
struct DesignError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Solves A^T X + X A + Q = 0 for X (Kronecker form; meant for n <= ~20).
// Throws DesignError when A and -A share an eigenvalue (no unique solution).
Eigen::MatrixXd solve_lyapunov(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Q);

// Stabilising solution P = P^T >= 0 of the CARE
//   A^T P + P A - P B R^-1 B^T P + Q = 0.
// Method: matrix sign function of the Hamiltonian (Gardiner-Laub, with
// determinant scaling) followed by Newton-Kleinman refinement. Throws
// DesignError when (A, B) is not stabilisable, (Q, A) has unobservable modes
// on the imaginary axis, or R is not positive definite.
Eigen::MatrixXd solve_care(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                           const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R);

// ||A^T P + P A - P B R^-1 B^T P + Q||_F, for checks.
double care_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                     const Eigen::MatrixXd& R, const Eigen::MatrixXd& P);

struct LqrResult {
  Eigen::MatrixXd K;                   // u = -K x minimises int x'Qx + u'Ru dt (thesis eq. 5.2.4)
  Eigen::MatrixXd P;                   // CARE solution
  Eigen::VectorXcd closed_loop_poles;  // eigenvalues of A - B K
};

// Matlab lqr(A, B, Q, R): K = R^-1 B^T P.
LqrResult lqr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
              const Eigen::MatrixXd& R);

// Real coefficients [c_0 ... c_{n-1}] of prod (s - p_i) = s^n + c_{n-1} s^{n-1} + ... + c_0.
// Complex poles must come in conjugate pairs (DesignError otherwise).
Eigen::VectorXd characteristic_polynomial(const std::vector<std::complex<double>>& poles);

// Single-input pole placement (Ackermann): row vector k such that the
// eigenvalues of A - b k are the given poles. Throws DesignError when (A, b)
// is not controllable or the pole count does not match.
Eigen::RowVectorXd place_poles(const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                               const std::vector<std::complex<double>>& poles);

// Poles of a second-order system with natural frequency omega_n [rad/s] and
// damping ratio zeta (> 0): a conjugate pair (zeta < 1) or two real poles.
std::vector<std::complex<double>> second_order_poles(double omega_n_radps, double zeta);

}  // namespace auvsil::math
