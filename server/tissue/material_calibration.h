#pragma once
// From continuum parameters (E, nu) to the stiffness of the normalised constraints of Teschner et
// al. 2004 ("A versatile and robust model for geometrically complex deformable solids").
// Matches the energy of a small uniform strain (derivation above lame_parameters()).

#include "server/tissue/material.h"

namespace hvss::tissue {

struct LameParameters {
  double mu;      // shear modulus [Pa]
  double lambda;  // first Lame parameter [Pa]
};

// Every constraint C is dimensionless (normalised by its rest value) and its energy is
// E_c = 1/2 k C^2 (Teschner 2004, Eq. 2), so every k below is an energy [J] = [Pa m^3]:
// a modulus times a volume. The calibration matches the energy of a small uniform strain eps
// with the linear-elastic energy density W = mu eps:eps + lambda/2 tr(eps)^2:
//
//  * Distance (edge e, C_e ~ d^T eps d for its unit direction d). With k_e = c * V_e, where V_e is
//    the sum of the volumes of the tetrahedra containing e, the edge energy becomes
//    sum_T V_T c/2 sum_{e in T} C_e^2. For isotropically distributed edge directions
//    <(d^T eps d)^2> = (2 eps:eps + tr(eps)^2) / 15, so the six edges of a tetrahedron give
//    V_T c (0.4 eps:eps + 0.2 tr(eps)^2). Matching mu: c = 2.5 mu. An edge network is a Cauchy
//    solid: it brings lambda_edges = mu with it (nu = 1/4).
//  * Volume (tetrahedron, C_V ~ tr(eps)): k_V = (lambda - mu) V0 supplies the missing bulk part,
//    so the total is lambda/2 tr(eps)^2. For nu < 1/4 this would be negative; it is clamped to 0
//    (the edges alone are then too stiff in compression by lambda_edges - lambda).
//  * Area (boundary triangle, C_A ~ in-plane tr(eps)): not part of the continuum energy; Teschner
//    uses it against surface folding. It gets a small membrane share
//    k_A = 0.1 mu A0 sqrt(A0) (a membrane of thickness sqrt(A0)), which stiffens only the outer
//    layer of elements.
//
// The isotropy assumption fails for structured meshes (a 5-tetrahedra cube split has axis and
// face-diagonal edges only), so the effective modulus differs from E by a mesh-dependent factor.
// tissue_test checks it on a uniformly stretched block (within [0.5, 2] x E);
// effective_modulus_test.cc measures it per mesh: ~1 % in E on gmsh's unstructured meshes, 35 %
// high on a structured one (docs/RESULTS.md, "Calibration of the mass-point model").
LameParameters lame_parameters(const Material& m);

// k [J] of the distance constraint of an edge whose incident tetrahedra have total volume
// `incident_volume` [m^3].
double distance_stiffness(const Material& m, double incident_volume);
// k [J] of the volume constraint of a tetrahedron of rest volume `rest_volume` [m^3].
double volume_stiffness(const Material& m, double rest_volume);
// k [J] of the area constraint of a boundary triangle of rest area `rest_area` [m^2].
double area_stiffness(const Material& m, double rest_area);

// The constants of the calibration, exposed for tests and documentation.
inline constexpr double kDistancePerShearModulus = 2.5;
inline constexpr double kAreaMembraneShare = 0.1;

}  // namespace hvss::tissue
