#include "auvsil/math/riccati.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>

namespace auvsil::math {
namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw DesignError(what);
}

bool all_finite(const Eigen::MatrixXd& m) {
  return m.allFinite();
}

double max_real_eigenvalue(const Eigen::MatrixXd& m) {
  const Eigen::VectorXcd ev = m.eigenvalues();
  double r = -std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < ev.size(); ++i) r = std::max(r, ev(i).real());
  return r;
}

}  // namespace

Eigen::MatrixXd solve_lyapunov(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Q) {
  const Eigen::Index n = A.rows();
  require(A.cols() == n && Q.rows() == n && Q.cols() == n, "solve_lyapunov: A and Q must be n x n");
  require(all_finite(A) && all_finite(Q), "solve_lyapunov: non-finite input");
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  // vec(A^T X + X A) = (I kron A^T + A^T kron I) vec(X)
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(n * n, n * n);
  const Eigen::MatrixXd At = A.transpose();
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) {
      L.block(i * n, j * n, n, n) += I(i, j) * At;  // I kron A^T
      L.block(i * n, j * n, n, n) += At(i, j) * I;  // A^T kron I
    }
  Eigen::FullPivLU<Eigen::MatrixXd> lu(L);
  require(lu.isInvertible(), "solve_lyapunov: A and -A share an eigenvalue (no unique solution)");
  const Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(Q.data(), n * n);
  const Eigen::VectorXd x = lu.solve(-q);
  Eigen::MatrixXd X = Eigen::Map<const Eigen::MatrixXd>(x.data(), n, n);
  return 0.5 * (X + X.transpose());
}

double care_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                     const Eigen::MatrixXd& R, const Eigen::MatrixXd& P) {
  const Eigen::MatrixXd G = B * R.ldlt().solve(B.transpose());
  return (A.transpose() * P + P * A - P * G * P + Q).norm();
}

Eigen::MatrixXd solve_care(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                           const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R) {
  const Eigen::Index n = A.rows();
  const Eigen::Index m = B.cols();
  require(n > 0 && A.cols() == n, "solve_care: A must be square and non-empty");
  require(B.rows() == n && m > 0, "solve_care: B must have as many rows as A");
  require(Q.rows() == n && Q.cols() == n, "solve_care: Q must be n x n");
  require(R.rows() == m && R.cols() == m, "solve_care: R must be m x m");
  require(all_finite(A) && all_finite(B) && all_finite(Q) && all_finite(R),
          "solve_care: non-finite input");
  require((Q - Q.transpose()).norm() <= 1e-9 * std::max(1.0, Q.norm()),
          "solve_care: Q must be symmetric");
  require((R - R.transpose()).norm() <= 1e-9 * std::max(1.0, R.norm()),
          "solve_care: R must be symmetric");
  Eigen::LLT<Eigen::MatrixXd> rllt(R);
  require(rllt.info() == Eigen::Success, "solve_care: R must be positive definite");
  {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> qe(Q);
    require(qe.eigenvalues().minCoeff() >= -1e-9 * std::max(1.0, Q.norm()),
            "solve_care: Q must be positive semidefinite");
  }
  const Eigen::MatrixXd G = B * rllt.solve(B.transpose());
  const Eigen::MatrixXd In = Eigen::MatrixXd::Identity(n, n);

  // Hamiltonian; its stable invariant subspace is span [I; P].
  Eigen::MatrixXd H(2 * n, 2 * n);
  H << A, -G, -Q, -A.transpose();

  // Matrix sign function by the scaled Newton iteration.
  Eigen::MatrixXd Z = H;
  bool converged = false;
  for (int it = 0; it < 100; ++it) {
    Eigen::PartialPivLU<Eigen::MatrixXd> lu(Z);
    const double det = lu.determinant();
    require(std::isfinite(det) && det != 0.0,
            "solve_care: Hamiltonian has eigenvalues on the imaginary axis "
            "(not stabilisable or unobservable marginal modes)");
    const Eigen::MatrixXd Zinv = lu.inverse();
    const double c = std::pow(std::abs(det), -1.0 / static_cast<double>(2 * n));
    const Eigen::MatrixXd Znext = 0.5 * (c * Z + Zinv / c);
    require(all_finite(Znext), "solve_care: sign iteration diverged");
    const double change = (Znext - Z).lpNorm<1>();
    Z = Znext;
    if (change <= 1e-13 * std::max(1.0, Z.lpNorm<1>())) {
      converged = true;
      break;
    }
  }
  require(converged, "solve_care: sign iteration did not converge (imaginary-axis eigenvalues)");

  // (W + I) [I; P] = 0  =>  [W12; W22 + I] P = -[W11 + I; W21]
  Eigen::MatrixXd lhs(2 * n, n), rhs(2 * n, n);
  lhs << Z.topRightCorner(n, n), Z.bottomRightCorner(n, n) + In;
  rhs << -(Z.topLeftCorner(n, n) + In), -Z.bottomLeftCorner(n, n);
  Eigen::MatrixXd P = lhs.colPivHouseholderQr().solve(rhs);
  P = 0.5 * (P + P.transpose());
  require(all_finite(P), "solve_care: no stabilising solution");

  // Newton-Kleinman refinement (each step a Lyapunov equation).
  double res = care_residual(A, B, Q, R, P);
  for (int it = 0; it < 20 && res > 1e-12 * std::max(1.0, P.norm()); ++it) {
    const Eigen::MatrixXd K = rllt.solve(B.transpose() * P);
    const Eigen::MatrixXd Ak = A - B * K;
    if (max_real_eigenvalue(Ak) >= 0.0) break;
    const Eigen::MatrixXd Pn = solve_lyapunov(Ak, Q + K.transpose() * R * K);
    const double resn = care_residual(A, B, Q, R, Pn);
    if (!(resn < res)) break;
    P = Pn;
    res = resn;
  }
  const Eigen::MatrixXd K = rllt.solve(B.transpose() * P);
  const double stab = max_real_eigenvalue(A - B * K);
  if (!(stab < 0.0) ||
      res > 1e-6 * std::max(1.0, P.norm() * (1.0 + A.norm() + G.norm() * P.norm()))) {
    std::ostringstream os;
    os << "solve_care: no stabilising solution (residual " << res << ", max closed-loop real part "
       << stab << ")";
    throw DesignError(os.str());
  }
  return P;
}

LqrResult lqr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
              const Eigen::MatrixXd& R) {
  LqrResult out;
  out.P = solve_care(A, B, Q, R);
  out.K = R.llt().solve(B.transpose() * out.P);
  out.closed_loop_poles = (A - B * out.K).eigenvalues();
  return out;
}

Eigen::VectorXd characteristic_polynomial(const std::vector<std::complex<double>>& poles) {
  const size_t n = poles.size();
  // Conjugate pairs check.
  std::vector<bool> used(n, false);
  for (size_t i = 0; i < n; ++i) {
    const auto p = poles[i];
    require(std::isfinite(p.real()) && std::isfinite(p.imag()), "pole placement: non-finite pole");
    if (std::abs(p.imag()) <= 1e-12 * std::max(1.0, std::abs(p))) continue;
    if (used[i]) continue;
    bool found = false;
    for (size_t j = 0; j < n; ++j) {
      if (j == i || used[j]) continue;
      if (std::abs(poles[j] - std::conj(p)) <= 1e-9 * std::max(1.0, std::abs(p))) {
        used[i] = used[j] = true;
        found = true;
        break;
      }
    }
    require(found, "pole placement: complex poles must come in conjugate pairs");
  }
  std::vector<std::complex<double>> c(n + 1, 0.0);  // c[k]: coefficient of s^k
  c[0] = 1.0;
  for (size_t i = 0; i < n; ++i) {
    for (size_t k = i + 1; k > 0; --k) c[k] = c[k - 1] - poles[i] * c[k];
    c[0] = -poles[i] * c[0];
  }
  Eigen::VectorXd out(static_cast<Eigen::Index>(n));
  for (size_t k = 0; k < n; ++k) out(static_cast<Eigen::Index>(k)) = c[k].real();
  return out;
}

Eigen::RowVectorXd place_poles(const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                               const std::vector<std::complex<double>>& poles) {
  const Eigen::Index n = A.rows();
  require(n > 0 && A.cols() == n && b.size() == n, "place_poles: A must be n x n and b n x 1");
  require(static_cast<Eigen::Index>(poles.size()) == n, "place_poles: need exactly n poles");
  require(all_finite(A) && all_finite(b), "place_poles: non-finite input");
  const Eigen::VectorXd c = characteristic_polynomial(poles);
  Eigen::MatrixXd C(n, n);
  C.col(0) = b;
  for (Eigen::Index i = 1; i < n; ++i) C.col(i) = A * C.col(i - 1);
  Eigen::FullPivLU<Eigen::MatrixXd> lu(C);
  lu.setThreshold(1e-10);
  require(lu.rank() == n, "place_poles: (A, b) is not controllable");
  // phi(A) = A^n + c_{n-1} A^{n-1} + ... + c_0 I (Horner)
  Eigen::MatrixXd phi = Eigen::MatrixXd::Identity(n, n);
  for (Eigen::Index k = n - 1; k >= 0; --k) phi = phi * A + c(k) * Eigen::MatrixXd::Identity(n, n);
  // k = e_n^T C^-1 phi(A)
  const Eigen::RowVectorXd row = lu.solve(Eigen::MatrixXd::Identity(n, n)).row(n - 1);
  return row * phi;
}

std::vector<std::complex<double>> second_order_poles(double omega_n_radps, double zeta) {
  require(std::isfinite(omega_n_radps) && omega_n_radps > 0.0, "second_order_poles: omega_n > 0");
  require(std::isfinite(zeta) && zeta > 0.0, "second_order_poles: zeta > 0");
  const double w = omega_n_radps;
  if (zeta < 1.0) {
    const double re = -zeta * w, im = w * std::sqrt(1.0 - zeta * zeta);
    return {{re, im}, {re, -im}};
  }
  const double d = w * std::sqrt(zeta * zeta - 1.0);
  return {{-zeta * w + d, 0.0}, {-zeta * w - d, 0.0}};
}

}  // namespace auvsil::math
