#include "bench/hvss_bench/bullet_peer.h"

// GCC 12 warns (-Wmaybe-uninitialized) inside the inline code of Bullet's own headers
// (btAlignedObjectArray's default fill value in btModifiedGramSchmidt); not ours to fix.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <BulletSoftBody/btDeformableBodySolver.h>
#include <BulletSoftBody/btDeformableLinearElasticityForce.h>
#include <BulletSoftBody/btDeformableMultiBodyConstraintSolver.h>
#include <BulletSoftBody/btDeformableMultiBodyDynamicsWorld.h>
#include <BulletSoftBody/btSoftBody.h>
#include <BulletSoftBody/btSoftBodyRigidBodyCollisionConfiguration.h>
#include <BulletSoftBody/btSoftRigidDynamicsWorld.h>
#include <btBulletDynamicsCommon.h>
#pragma GCC diagnostic pop

#include <cmath>

namespace hvss::bench {
namespace {

// Bullet's deformable solver with its Krylov iteration cap set (Bullet fixes it at 300 in its
// constructor and has no setter; the solvers are protected members).
class CappedDeformableSolver final : public btDeformableBodySolver {
 public:
  explicit CappedDeformableSolver(int max_iterations) {
    if (max_iterations > 0) {
      m_cg.m_maxIterations = max_iterations;
      m_cr.m_maxIterations = max_iterations;
    }
  }
};

// Runs `f` when it goes out of scope: the bodies leave the world before they are destroyed.
template <class F>
struct AtScopeExit {
  F f;
  ~AtScopeExit() { f(); }
};
template <class F>
AtScopeExit(F) -> AtScopeExit<F>;

btVector3 to_bt(const Eigen::Vector3d& v) {
  return {static_cast<btScalar>(v.x()), static_cast<btScalar>(v.y()), static_cast<btScalar>(v.z())};
}

btTransform pose(const Eigen::Vector3d& centre) {
  btTransform t;
  t.setIdentity();
  t.setOrigin(to_bt(centre));
  return t;
}

// The soft body's node positions into `positions`, the sphere's penetration into `step`;
// whether every position is finite.
bool record_positions(const btSoftBody& psb, const PeerBody& body, const Eigen::Vector3d& centre,
                      double radius, std::vector<Eigen::Vector3d>& positions, PeerStep& step) {
  positions.resize(static_cast<std::size_t>(psb.m_nodes.size()));
  bool finite = true;
  for (int i = 0; i < psb.m_nodes.size(); ++i) {
    const btVector3& x = psb.m_nodes[i].m_x;
    positions[static_cast<std::size_t>(i)] = {x.x(), x.y(), x.z()};
    finite = finite && positions[static_cast<std::size_t>(i)].allFinite();
  }
  step.penetration = sphere_penetration(positions, body.surface, centre, radius);
  return finite;
}

// What both worlds detect collisions with: the soft/rigid configuration, its dispatcher, a
// dynamic AABB tree broadphase.
struct Collision {
  btSoftBodyRigidBodyCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
};

// Zero gravity for the rigid and the soft bodies, and the sparse SDF of the tool at `voxel`.
void set_up(btDiscreteDynamicsWorld& world, btSoftBodyWorldInfo& info, double voxel) {
  world.setGravity(btVector3(0, 0, 0));
  info.m_gravity.setValue(0, 0, 0);
  info.m_sparsesdf.setDefaultVoxelsz(static_cast<btScalar>(voxel));
  info.m_sparsesdf.Reset();
}

// The soft body set up for contact with the tool, in `world`'s units and flags.
void configure(btSoftBody& psb, const BulletPeerOptions& o) {
  psb.getCollisionShape()->setMargin(static_cast<btScalar>(o.margin));
  psb.m_cfg.kDF = 0;  // frictionless
  psb.m_sleepingThreshold = 0;
  psb.setActivationState(DISABLE_DEACTIVATION);
}

}  // namespace

std::unique_ptr<btSoftBody> make_soft_body(btSoftBodyWorldInfo& world, const PeerBody& body) {
  const int n = static_cast<int>(body.points.size());
  std::vector<btVector3> x;
  x.reserve(body.points.size());
  for (const auto& p : body.points) x.push_back(to_bt(p));
  const std::vector<double> lumped = lumped_masses(body);
  std::vector<btScalar> m(lumped.size());
  for (std::size_t i = 0; i < lumped.size(); ++i) {
    m[i] = body.fixed[i] ? 0 : static_cast<btScalar>(lumped[i]);  // mass 0: a fixed node
  }
  auto psb = std::make_unique<btSoftBody>(&world, n, x.data(), m.data());
  for (int i = 0; i < n; ++i) psb->m_nodes[i].index = i;  // the FEM forces' row of the node
  for (const auto& t : body.tets) psb->appendTetra(t[0], t[1], t[2], t[3]);
  for (const auto& [a, b] : unique_edges(body.tets)) psb->appendLink(a, b, nullptr, false);
  for (const auto& f : body.surface) psb->appendFace(f[0], f[1], f[2]);
  psb->initializeDmInverse();
  // The deformation measures start at rest (F = I), refreshed by every step.
  btSoftBody::TetraScratch rest;
  rest.m_F.setIdentity();
  rest.m_cofF.setIdentity();
  rest.m_corotation.setIdentity();
  rest.m_trace = 3;
  rest.m_J = 1;
  psb->m_tetraScratches.resize(psb->m_tetras.size(), rest);
  psb->m_tetraScratchesTn.resize(psb->m_tetras.size(), rest);
  return psb;
}

PeerRecord run_bullet_deformable(const PeerBody& body, const scene::Trajectory& path, double radius,
                                 const BulletPeerOptions& o) {
  Collision c;
  CappedDeformableSolver body_solver(o.cg_iterations);
  btDeformableMultiBodyConstraintSolver solver;
  solver.setDeformableSolver(&body_solver);
  btDeformableMultiBodyDynamicsWorld world(&c.dispatcher, &c.broadphase, &solver, &c.config,
                                           &body_solver);
  btSoftBodyWorldInfo& info = world.getWorldInfo();
  set_up(world, info, o.sdf_voxel);
  // Implicit elasticity needs the projection contact mode: in Bullet's default mode (Lagrange
  // multipliers) the KKT preconditioner does not implement it ("implicit not implemented", and
  // the solve returns zero). Projection mode solves with CG.
  world.setUseProjection(true);
  world.setImplicit(true);
  world.setLineSearch(false);

  const Lame l = lame(body.material.youngs_modulus, body.material.poisson_ratio);
  btDeformableLinearElasticityForce material(static_cast<btScalar>(l.mu),
                                             static_cast<btScalar>(l.lambda), 0,
                                             static_cast<btScalar>(body.material.damping_s));
  auto psb = make_soft_body(info, body);
  configure(*psb, o);
  psb->m_cfg.kKHR = 1;  // contact hardness with kinematic bodies (Bullet's demos)
  psb->m_cfg.kCHR = 1;
  // Node contacts only: with face contacts as well (SDF_RDF) the body rang in projection mode,
  // surface nodes at up to 6 m/s and the support reaction swinging +-0.5 N during the hold.
  psb->m_cfg.collisions = btSoftBody::fCollision::SDF_RD | btSoftBody::fCollision::SDF_RDN;
  psb->setCollisionFlags(0);

  btSphereShape shape(static_cast<btScalar>(radius));
  btDefaultMotionState motion(pose(path.position(0)));
  btRigidBody::btRigidBodyConstructionInfo tool_info(0, &motion, &shape);
  tool_info.m_friction = 0;
  btRigidBody tool(tool_info);
  tool.setCollisionFlags(tool.getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT);
  tool.setActivationState(DISABLE_DEACTIVATION);

  world.addSoftBody(psb.get());
  world.addForce(psb.get(), &material);
  world.addRigidBody(&tool);
  const AtScopeExit leave{[&] {
    world.removeRigidBody(&tool);
    world.removeSoftBody(psb.get());
  }};

  std::vector<Eigen::Vector3d> positions;
  btAlignedObjectArray<btVector3> forces;
  return run_press(
      path, o.dt,
      [&](std::size_t, const Eigen::Vector3d& centre) {
        motion.setWorldTransform(pose(centre));  // the kinematic body's pose at the step's end
        world.stepSimulation(static_cast<btScalar>(o.dt), 0);
      },
      [&](PeerStep& s, const Eigen::Vector3d& centre) {
        const bool finite = record_positions(*psb, body, centre, radius, positions, s);
        // The support reaction: Bullet's elastic and damping forces at the state after the step
        // (the deformation measures refreshed from it), summed over the fixed nodes, negated.
        psb->updateDeformation();
        forces.resize(psb->m_nodes.size(), btVector3(0, 0, 0));
        for (int k = 0; k < forces.size(); ++k) forces[k].setZero();
        material.addScaledForces(1, forces);
        double reaction = 0;
        for (int k = 0; k < psb->m_nodes.size(); ++k) {
          if (body.fixed[static_cast<std::size_t>(k)]) reaction -= forces[k].z();
        }
        s.reaction_z = reaction;
        s.force_z = reaction;
        return finite;
      });
}

PeerRecord run_bullet_classic(const PeerBody& body, const scene::Trajectory& path, double radius,
                              const BulletPeerOptions& o) {
  Collision c;
  btSequentialImpulseConstraintSolver solver;
  btSoftRigidDynamicsWorld world(&c.dispatcher, &c.broadphase, &solver, &c.config, nullptr);
  btSoftBodyWorldInfo& info = world.getWorldInfo();
  set_up(world, info, o.sdf_voxel);
  info.air_density = 0;

  auto psb = make_soft_body(info, body);
  configure(*psb, o);
  psb->m_cfg.piterations = o.classic_iterations;

  const auto mass = static_cast<btScalar>(o.classic_tool_mass);
  btSphereShape shape(static_cast<btScalar>(radius));
  btVector3 inertia(0, 0, 0);
  shape.calculateLocalInertia(mass, inertia);
  btRigidBody::btRigidBodyConstructionInfo tool_info(mass, nullptr, &shape, inertia);
  tool_info.m_friction = 0;
  btRigidBody tool(tool_info);
  tool.setActivationState(DISABLE_DEACTIVATION);

  world.addSoftBody(psb.get());
  world.addRigidBody(&tool);
  const AtScopeExit leave{[&] {
    world.removeRigidBody(&tool);
    world.removeSoftBody(psb.get());
  }};

  std::vector<Eigen::Vector3d> positions;
  btVector3 v(0, 0, 0);
  return run_press(
      path, o.dt,
      [&](std::size_t i, const Eigen::Vector3d& centre) {
        // On the path: at the step's start with the velocity that takes it to the step's end.
        const Eigen::Vector3d from = path.position(static_cast<double>(i) * o.dt);
        v = to_bt((centre - from) / o.dt);
        tool.setWorldTransform(pose(from));
        tool.setInterpolationWorldTransform(pose(from));
        tool.setLinearVelocity(v);
        tool.setInterpolationLinearVelocity(v);
        tool.setAngularVelocity(btVector3(0, 0, 0));
        tool.setInterpolationAngularVelocity(btVector3(0, 0, 0));
        world.stepSimulation(static_cast<btScalar>(o.dt), 0);
      },
      [&](PeerStep& s, const Eigen::Vector3d& centre) {
        const bool finite = record_positions(*psb, body, centre, radius, positions, s);
        // The impulses the soft body's contacts applied to the tool over the step, per dt.
        s.force_z = static_cast<double>(mass) * (tool.getLinearVelocity().z() - v.z()) / o.dt;
        s.reaction_z = std::nan("");
        return finite;
      });
}

}  // namespace hvss::bench
