#pragma once
// Corotational linear tetrahedron (Müller & Gross 2004): the accuracy tier of the tissue model,
// chosen per body (body_spec.h) on the same tetrahedra as the Teschner constraints. Its force is
// the exact gradient of an energy; its stiffness is the warped R K R^T (see CorotationalTet).

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <span>

#include "common/mesh/tet_mesh.h"
#include "server/tissue/rotation_extraction.h"

namespace hvss::tissue {

// Müller & Gross 2004, "Interactive virtual materials" (Graphics Interface 2004): linear FEM is
// exact for small strains but its strain u = x - X grows without bound under rotation, so a rotated
// element pushes back ("ghost forces"). Stiffness warping measures the displacement in the
// element's rotated frame, f = -R K (R^T x - X), with R the rotation of the polar decomposition
// F = R S of the deformation gradient F = Ds Dm^-1 (Ds, Dm: current / rest edge matrices). A
// rigid rotation then has zero force (tested).
//
// With b_j the rest shape-function gradients (rows of Dm^-1 for nodes 1..3, b_0 = -sum), the
// displacement gradient in the rotated frame is R^T F - I = S - I, symmetric, so the linear
// strain is eps = S - I and the element is the hyperelastic "corotated linear" material
//   W = V0 (mu eps:eps + lambda/2 tr(eps)^2),   P = dW/dF / V0 = R (2 mu eps + lambda tr(eps) I),
//   f_j = -V0 P b_j
// (McAdams et al. 2011, "Efficient elasticity for character skinning with contact and
// collisions", SIGGRAPH 2011: the terms from dR/dx vanish against the symmetric stress). The force
// is therefore the exact gradient of an energy (tested against finite differences of W).
//
// Stiffness: Müller & Gross's warped stiffness K_w = R K R^T, K the rest element stiffness. With
// the rotated gradients c_j = R b_j its blocks are
//   K_ij = V0 (mu (c_i . c_j) I + mu c_j c_i^T + lambda c_i c_j^T),
// and its product needs no rotation at all: with H = sum_j p_j c_j^T,
//   (K_w p)_i = V0 (mu (H + H^T) + lambda tr(H) I) c_i.
// K_w is symmetric positive semi-definite with the translations as null space. It is the exact
// derivative of the force at any rotated, unstrained state, and differs from it by the stress
// times dR/dx (O(strain)) otherwise; exact_force_differential() has the full derivative (the
// derivative of the polar decomposition, as in Twigg & Kacic-Alesic 2010, "Point cloud glue",
// SCA 2010:
// R^T dR = [w]x with (tr(S) I - S) w = axial(G - G^T), G = R^T dF), for the tests that show
// that. The implicit integrator uses K_w, as Müller & Gross do: it is PSD (the full tangent is
// not under compression), and one Newton step per time step only needs a consistent force.
//
// Damping: D = damping_s K_w (Rayleigh, stiffness-proportional), the FEM counterpart of the
// Teschner constraints' k_d = damping_s k.
struct CorotationalTet {
  std::array<mesh::Index, 4> nodes;  // global; positively oriented at rest
  std::array<Eigen::Vector3d, 3> b;  // rest gradients of nodes 1..3 (rows of Dm^-1) [1/m]
  double volume;                     // V0 > 0 [m^3]
  double mu, lambda;                 // Lame parameters [Pa]
  double damping;                    // damping_s [s]: D = damping_s K_w
  // Warm start of the polar decomposition: a cache, not state. rotation() returns the polar
  // rotation of the current F to RotationExtraction::tolerance whatever it holds.
  mutable WarmRotation warm;

  // Builds the element of the rest tetrahedron (x0, x1, x2, x3); throws std::invalid_argument
  // unless its signed volume is positive.
  static CorotationalTet make(const std::array<mesh::Index, 4>& nodes,
                              const std::array<Eigen::Vector3d, 4>& rest, double mu, double lambda,
                              double damping_s);

  // F = sum_{j=1..3} (x_j - x_0) b_j^T.
  Eigen::Matrix3d deformation_gradient(std::span<const Eigen::Vector3d> x) const {
    const Eigen::Vector3d& x0 = x[nodes[0]];
    return (x[nodes[1]] - x0) * b[0].transpose() + (x[nodes[2]] - x0) * b[1].transpose() +
           (x[nodes[3]] - x0) * b[2].transpose();
  }

  // The polar rotation of F (updates the warm start).
  const Eigen::Matrix3d& rotation(const Eigen::Matrix3d& f) const {
    extract_rotation(f, warm);
    return warm.r;
  }

  // Everything a force or a linearisation needs at x: R, the rotated gradients c_1..c_3
  // (c_0 = -sum), the first Piola stress P = R sigma, and the energy.
  struct Evaluation {
    Eigen::Matrix3d r;
    std::array<Eigen::Vector3d, 3> c;
    Eigen::Matrix3d p;
    double energy;
  };
  Evaluation evaluate(std::span<const Eigen::Vector3d> x) const {
    update_rotation(x);
    return evaluate_rotated(x);
  }
  // The two halves of evaluate(): the polar rotation of F at x into the warm start, then
  // everything else at that rotation. The linearisation runs the first over all elements before
  // the second: one element's extraction is a long chain of dependent operations (two divisions
  // and a square root), and a short loop of independent chains lets the processor overlap them.
  void update_rotation(std::span<const Eigen::Vector3d> x) const {
    extract_rotation(deformation_gradient(x), warm);
  }
  Evaluation evaluate_rotated(std::span<const Eigen::Vector3d> x) const {
    Evaluation e;
    const Eigen::Matrix3d f = deformation_gradient(x);
    e.r = warm.r;
    const Eigen::Matrix3d s = e.r.transpose() * f;
    // S is symmetric at the exact polar rotation; its symmetric part is the strain either way.
    const Eigen::Matrix3d eps = 0.5 * (s + s.transpose()) - Eigen::Matrix3d::Identity();
    const double tr = eps.trace();
    Eigen::Matrix3d sigma = (2 * mu) * eps;
    sigma.diagonal().array() += lambda * tr;
    e.p = e.r * sigma;
    e.energy = volume * (mu * eps.squaredNorm() + 0.5 * lambda * tr * tr);
    for (int j = 0; j < 3; ++j) e.c[j] = e.r * b[j];
    return e;
  }

  // (K_w p)_i / V0 for the rotated gradients c: the linear stress of H = sum_j p_j c_j^T,
  // applied to c_i; returns the stress, out[j] = stress c_j for j = 1..3 (node 0: -sum).
  Eigen::Matrix3d warped_stress(const std::array<Eigen::Vector3d, 3>& c,
                                std::span<const Eigen::Vector3d> p) const {
    const Eigen::Vector3d& p0 = p[nodes[0]];
    const Eigen::Matrix3d h = (p[nodes[1]] - p0) * c[0].transpose() +
                              (p[nodes[2]] - p0) * c[1].transpose() +
                              (p[nodes[3]] - p0) * c[2].transpose();
    Eigen::Matrix3d sigma = mu * (h + h.transpose());
    sigma.diagonal().array() += lambda * h.trace();
    return sigma;
  }

  // Internal force on the four nodes at (x, v): elastic -V0 P b_j plus damping -damping_s K_w v.
  // Returns the elastic energy.
  double forces(std::span<const Eigen::Vector3d> x, std::span<const Eigen::Vector3d> v,
                std::array<Eigen::Vector3d, 4>& f) const;

  // The exact derivative of the elastic force along dx (rotation derivative included), and the
  // warped-stiffness approximation -K_w dx the integrator uses; both on the four nodes.
  void exact_force_differential(std::span<const Eigen::Vector3d> x,
                                std::span<const Eigen::Vector3d> dx,
                                std::array<Eigen::Vector3d, 4>& df) const;
  void warped_force_differential(std::span<const Eigen::Vector3d> x,
                                 std::span<const Eigen::Vector3d> dx,
                                 std::array<Eigen::Vector3d, 4>& df) const;
};

}  // namespace hvss::tissue
