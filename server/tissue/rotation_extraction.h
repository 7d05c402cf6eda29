#pragma once
// The rotation R of the polar decomposition A = R S (S symmetric positive definite), by the
// fixed-point iteration of Müller, Bender, Chentanez & Macklin 2016, "A robust method to extract
// the rotational part of deformations" (Motion in Games 2016), with a Newton step once it is
// safe. Always returns a rotation, never NaN (see extract_rotation).

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>

namespace hvss::tissue {

struct RotationExtraction {
  // Stop when the rotation is known to this [rad]. A rotation off by d changes the element's
  // strain only by O(d strain) (sym([d]x S) vanishes at S = I) and turns its force by d: a
  // relative force error ~d, against the implicit solve's 1e-2 CG tolerance. The error does not
  // accumulate: each step starts from the last rotation and every computed update is applied,
  // so a body at rest converges to the exact rotation. 1e-4 costs one Newton update per element
  // and step in the moving kidney (an update of a leaves ~a^2); at 1e-10 the extraction costs 20 %
  // of an FEM kidney step. Tests that compare with an SVD ask for 1e-12.
  double tolerance = 1e-4;
  int max_iterations = 60;
};

// A rotation as a unit quaternion and its matrix, kept consistent: the warm start of the
// extraction and its result (the matrix is cached because converting costs as much as a third
// of an update).
struct WarmRotation {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  WarmRotation() = default;
  explicit WarmRotation(const Eigen::Quaterniond& start)
      : q(start.normalized()), r(q.toRotationMatrix()) {}
};

// In the current rotated frame M = R^T A and u = axial(M - M^T) (= sum_i e_i x M e_i, the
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
//
// Updates `warm` to the rotation of the polar decomposition of a; returns the number of updates
// made.
inline int extract_rotation(const Eigen::Matrix3d& a, WarmRotation& warm,
                            const RotationExtraction& options = {}) {
  Eigen::Quaterniond& q = warm.q;
  Eigen::Matrix3d& r = warm.r;
  int it = 0;
  while (it < options.max_iterations) {
    const Eigen::Matrix3d m = r.transpose() * a;
    const Eigen::Vector3d u(m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1));
    const double tr = m.trace();
    // B = tr(M) I - sym(M), solved in closed form (cofactors); Newton only when B is positive
    // definite with pivots above 1e-3 |tr M| (a nearly singular B would throw the step far).
    const double b00 = tr - m(0, 0), b11 = tr - m(1, 1), b22 = tr - m(2, 2);
    const double b01 = -0.5 * (m(0, 1) + m(1, 0)), b02 = -0.5 * (m(0, 2) + m(2, 0)),
                 b12 = -0.5 * (m(1, 2) + m(2, 1));
    const double c00 = b11 * b22 - b12 * b12, c01 = b02 * b12 - b01 * b22,
                 c02 = b01 * b12 - b02 * b11;
    const double minor2 = b00 * b11 - b01 * b01;
    const double det = b00 * c00 + b01 * c01 + b02 * c02;
    const double floor = 1e-3 * std::abs(tr);
    const bool newton = b00 > floor && minor2 > floor * b00 && det > floor * minor2;
    Eigen::Vector3d w;
    if (newton) {
      const double c11 = b00 * b22 - b02 * b02, c12 = b01 * b02 - b00 * b12;
      w = Eigen::Vector3d(c00 * u.x() + c01 * u.y() + c02 * u.z(),
                          c01 * u.x() + c11 * u.y() + c12 * u.z(),
                          c02 * u.x() + c12 * u.y() + minor2 * u.z()) /
          det;
    } else {
      w = u / (std::abs(tr) + 1e-9);
    }
    const double angle = w.norm();
    if (!(angle > 0)) break;  // exact (or a NaN input: keep q)
    if (angle < 0.1) {
      // exp(w) to first order, (1, w/2) normalised: no trigonometry in the hot path. It turns by
      // 2 atan(|w|/2) instead of |w| (0.08 % less at 0.1 rad), the same fixed point.
      q = q * Eigen::Quaterniond(1.0, 0.5 * w.x(), 0.5 * w.y(), 0.5 * w.z());
    } else {
      q = q * Eigen::Quaterniond(Eigen::AngleAxisd(std::min(angle, 1.0), w / angle));
    }
    q.normalize();
    r = q.toRotationMatrix();
    ++it;
    // The update is applied even when it is below the tolerance (it is already paid for). Newton
    // converges quadratically: after a step of |w| the error left is ~|w|^2, so a step below
    // sqrt(tolerance) needs no further evaluation to confirm it; a Müller step leaves ~2/3 |w|.
    if (angle * (newton ? angle : 1.0) <= options.tolerance) break;
  }
  return it;
}

}  // namespace hvss::tissue
