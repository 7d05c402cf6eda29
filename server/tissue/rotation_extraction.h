#pragma once
// The rotation R of the polar decomposition A = R S (S symmetric positive definite), by the
// fixed-point iteration of Müller, Bender, Chentanez & Macklin 2016, "A robust method to extract
// the rotational part of deformations" (Motion in Games 2016), with a Newton step once it is
// safe. In the current rotated frame M = R^T A and u = axial(M - M^T) (= sum_i e_i x M e_i, the
// paper's sum_i r_i x a_i in that frame); R <- R exp([w]x) with
//   Müller et al.:  w = u / (|tr M| + 1e-9),
//   Newton:         w = (tr(M) I - sym(M))^-1 u,
// the second from linearising sym(exp(-[w]x) M) = exp(-[w]x) M (the rotation derivative of the
// polar decomposition, corotational_tet.h). Near the answer M ~ S, and Müller et al.'s step
// shrinks the error only by ~S / tr(S) ~ 1/3 per iteration (measured: 13 iterations from a
// 1e-4 rad warm start to 1e-10), while Newton's converges quadratically (1-2). Newton's matrix
// is positive definite exactly when tr(R^T A) is at a strict local maximum along every rotation
// axis; where it is not (far from the answer, a flat element), the robust Müller step is taken.
// For det A > 0 the only maximum of tr(R^T A) is the polar rotation; for an inverted or flat A
// the iteration still returns a rotation (the maximiser of tr(R^T A), which is what keeps a
// corotational element's force pointing back out of the inversion) and never NaN: the
// quaternion is renormalised every iteration and the Müller denominator cannot vanish.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>

namespace hvss::tissue {

struct RotationExtraction {
  // Stop when the update angle |w| is below this [rad]. The element force is the exact
  // gradient of its energy only at the exact polar rotation (corotational_tet.h); 1e-10 rad
  // leaves a relative force error of that order.
  double tolerance = 1e-10;
  int max_iterations = 60;
};

// Updates q (the warm start, unit) to the rotation of the polar decomposition of a; returns the
// number of iterations run.
inline int extract_rotation(const Eigen::Matrix3d& a, Eigen::Quaterniond& q,
                            const RotationExtraction& options = {}) {
  int it = 0;
  for (; it < options.max_iterations; ++it) {
    const Eigen::Matrix3d m = q.toRotationMatrix().transpose() * a;
    const Eigen::Vector3d u(m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1));
    const double tr = m.trace();
    Eigen::Matrix3d b = -0.5 * (m + m.transpose());
    b.diagonal().array() += tr;
    const Eigen::LLT<Eigen::Matrix3d> newton(b);
    Eigen::Vector3d w;
    // Newton only with a well-conditioned matrix (a nearly singular one would throw the step far).
    if (newton.info() == Eigen::Success &&
        newton.matrixLLT().diagonal().minCoeff() > 0.03 * std::sqrt(std::abs(tr))) {
      w = newton.solve(u);
    } else {
      w = u / (std::abs(tr) + 1e-9);
    }
    const double angle = w.norm();
    if (!(angle > options.tolerance)) break;  // converged (or a NaN input: keep q)
    if (angle < 0.1) {
      // exp(w) to first order, (1, w/2) normalised: no trigonometry in the hot path. It turns by
      // 2 atan(|w|/2) instead of |w| (0.08 % less at 0.1 rad), the same fixed point.
      q = q * Eigen::Quaterniond(1.0, 0.5 * w.x(), 0.5 * w.y(), 0.5 * w.z());
    } else {
      q = q * Eigen::Quaterniond(Eigen::AngleAxisd(std::min(angle, 1.0), w / angle));
    }
    q.normalize();
  }
  return it;
}

}  // namespace hvss::tissue
