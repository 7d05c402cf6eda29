#pragma once
// The two Bullet runs of `hvss-bench peer` (peer.h), from the same PeerBody and press path as the
// hvss runs, one step of Bullet per hvss server step (its fixed step, no sub-steps):
//   deformable  btDeformableMultiBodyDynamicsWorld + btDeformableBodySolver, implicit (one
//               linearised backward-Euler solve per step, like hvss's integrator), the material as
//               btDeformableLinearElasticityForce: corotated linear elasticity (hvss's FEM tier)
//               with Lamé parameters of (E, nu) and stiffness-proportional damping
//               beta = damping_s (hvss's D = damping_s K), no mass-proportional damping. Contacts
//               as velocity projections (setUseProjection): Bullet's default contact mode
//               (Lagrange multipliers) does not implement the implicit step (its KKT
//               preconditioner prints "implicit not implemented" and the solve returns zero).
//               The solve is CG capped at `cg_iterations`; Bullet 3.24 never fills the mass
//               preconditioner of this mode, so the CG runs unpreconditioned, as shipped. The
//               tool is a kinematic sphere; contacts on the nodes only (see bullet_peer.cc).
//               Force: the support reaction (PeerStep::reaction_z), from Bullet's own force
//               object at the state after the step: the projected contact velocities never
//               reach the sphere as impulses (a kinematic body receives none anyway).
//   classic     btSoftRigidDynamicsWorld + btSoftBody (the default solver): position-based links
//               on the tetrahedra's edges (Bullet's default material, kLST = 1) with
//               `classic_iterations` position iterations. It has no Young's modulus or Poisson
//               ratio; mass and the fixed nodes are the body's. Force: the contact impulses / dt
//               on the sphere, which is why the sphere is here a heavy (1000 kg) body set to the
//               path's pose and velocity before every step: its velocity change over the step is
//               what Bullet applied to it (a kinematic body receives no impulses), and the
//               1e-7 mass ratio to a node makes it kinematic in effect.
// Both: zero gravity (the hvss scenes run without it), frictionless contact (hvss's contact
// pushes along the surface normal), the lumped masses of the hvss tissue, Bullet's default
// single-precision build (Debian's libbullet-dev), and its deactivation off (a sleeping soft body
// would let the kinematic tool pass through it). Built only with Bullet (HVSS_WITH_BULLET).

#include "bench/hvss_bench/peer_body.h"
#include "common/scene/trajectory.h"

#include <memory>

class btSoftBody;
struct btSoftBodyWorldInfo;

namespace hvss::bench {

struct BulletPeerOptions {
  double dt = 0.004;       // s, the hvss scene's server period
  int cg_iterations = 10;  // deformable: CG cap per solve; 0: Bullet's own (300, to its tolerance)
  int classic_iterations = 10;      // classic: position iterations per step (Bullet's default is 1)
  double margin = 1e-4;             // m, the soft body's collision margin (Bullet's default: 0.25)
  double sdf_voxel = 0.0025;        // m, the sparse SDF's voxel (cells of 3^3 samples)
  double classic_tool_mass = 1000;  // kg
};

// A btSoftBody over `body`: one node per point (positions, lumped masses, mass 0 on the fixed
// nodes, node index = point index), its tetrahedra, a link per unique edge and a face per
// boundary triangle, with the rest shapes the FEM forces need (Dm^-1, scratches). Not in a world.
// (Destroying it needs <BulletSoftBody/btSoftBody.h>.)
std::unique_ptr<btSoftBody> make_soft_body(btSoftBodyWorldInfo& world, const PeerBody& body);

PeerRecord run_bullet_deformable(const PeerBody& body, const scene::Trajectory& path,
                                 double tool_radius, const BulletPeerOptions& options);
PeerRecord run_bullet_classic(const PeerBody& body, const scene::Trajectory& path,
                              double tool_radius, const BulletPeerOptions& options);

}  // namespace hvss::bench
