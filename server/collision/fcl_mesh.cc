// The single translation unit that includes FCL (see fcl_mesh.h for why).
#include "server/collision/fcl_mesh.h"

#include <fcl/fcl.h>

#include <algorithm>
#include <stdexcept>

namespace hvss::collision {

namespace {

std::vector<fcl::Vector3d> to_fcl(std::span<const Eigen::Vector3d> vertices) {
  return {vertices.begin(), vertices.end()};
}

}  // namespace

// AABB: refitting it bottom-up after every deformation is cheap and exact (merged child boxes
// are the parent box). FCL 0.7's OBBRSS bottom-up refit misses touching triangles (the
// refit-vs-fresh test), and its top-down refit (correct) costs ~5 ms on 2000 triangles.
struct FclMesh::Impl {
  std::shared_ptr<fcl::BVHModel<fcl::AABBd>> model;
  std::size_t triangle_count = 0;
  std::vector<mesh::Triangle> triangles;  // same order as the model's tri_indices
  // FCL builds one triangle per leaf; refit() relies on it and falls back to FCL's own refit
  // should a future version pack more.
  bool single_triangle_leaves = true;
};

FclMesh::FclMesh(std::span<const Eigen::Vector3d> vertices,
                 std::span<const mesh::Triangle> triangles) {
  auto model = std::make_shared<fcl::BVHModel<fcl::AABBd>>();
  std::vector<fcl::Triangle> tris;
  tris.reserve(triangles.size());
  for (const auto& t : triangles) tris.emplace_back(t[0], t[1], t[2]);
  const auto verts = to_fcl(vertices);
  if (model->beginModel(static_cast<int>(tris.size()), static_cast<int>(verts.size())) !=
          fcl::BVH_OK ||
      model->addSubModel(verts, tris) != fcl::BVH_OK || model->endModel() != fcl::BVH_OK) {
    throw std::runtime_error("FclMesh: FCL could not build the BVH");
  }
  bool single = true;
  for (int i = 0; i < model->getNumBVs(); ++i) {
    const auto& node = model->getBV(i);
    if (node.isLeaf() && node.num_primitives != 1) single = false;
  }
  impl_ = std::make_unique<Impl>(
      Impl{std::move(model), tris.size(), {triangles.begin(), triangles.end()}, single});
}

FclMesh::~FclMesh() = default;
FclMesh::FclMesh(FclMesh&&) noexcept = default;
FclMesh& FclMesh::operator=(FclMesh&&) noexcept = default;

void FclMesh::refit(std::span<const Eigen::Vector3d> vertices) {
  auto& model = *impl_->model;
  if (vertices.size() != static_cast<std::size_t>(model.num_vertices)) {
    throw std::invalid_argument("FclMesh::refit: vertex count changed");
  }
  if (!impl_->single_triangle_leaves) {
    const auto verts = to_fcl(vertices);
    if (model.beginUpdateModel() != fcl::BVH_OK || model.updateSubModel(verts) != fcl::BVH_OK ||
        model.endUpdateModel(/*refit=*/true, /*bottomup=*/true) != fcl::BVH_OK) {
      throw std::runtime_error("FclMesh: FCL could not refit the BVH");
    }
    return;
  }
  // Same bottom-up refit as endUpdateModel(true, true), ~5x faster (measured 78 us -> ~16 us on
  // 2000 triangles): FCL's version also keeps the previous vertices and fits every leaf box
  // around the old and the new triangle (for continuous collision, unused here). FCL assigns
  // children indices after their parent's, so one reverse sweep visits children first.
  // The box arithmetic is written out: libfcl exports AABB's members and Triangle::operator[]
  // out of line, and calling through the PLT per node would be most of the cost.
  std::copy(vertices.begin(), vertices.end(), model.vertices);
  for (int i = model.getNumBVs() - 1; i >= 0; --i) {
    fcl::BVNode<fcl::AABBd>& node = model.getBV(i);
    if (node.first_child < 0) {  // leaf: first_child = -(triangle + 1)
      const mesh::Triangle& t = impl_->triangles[static_cast<std::size_t>(-(node.first_child + 1))];
      const fcl::Vector3d& a = model.vertices[t[0]];
      const fcl::Vector3d& b = model.vertices[t[1]];
      const fcl::Vector3d& c = model.vertices[t[2]];
      node.bv.min_ = a.cwiseMin(b).cwiseMin(c);
      node.bv.max_ = a.cwiseMax(b).cwiseMax(c);
    } else {
      const fcl::AABBd& l = model.getBV(node.first_child).bv;
      const fcl::AABBd& r = model.getBV(node.first_child + 1).bv;
      node.bv.min_ = l.min_.cwiseMin(r.min_);
      node.bv.max_ = l.max_.cwiseMax(r.max_);
    }
  }
  model.computeLocalAABB();
}

std::vector<int> FclMesh::sphere_triangles(const Eigen::Vector3d& centre, double radius) const {
  const fcl::Sphered sphere(radius);
  const fcl::Transform3d sphere_pose{fcl::Translation3d(centre)};
  // enable_contact = false: FCL still reports every touching triangle, it just skips computing the
  // contact point / depth we would throw away anyway.
  const fcl::CollisionRequestd request(impl_->triangle_count, /*enable_contact=*/false);
  fcl::CollisionResultd result;
  // The traversal is run directly rather than through fcl::collide: for a BVHModel<AABB>, FCL
  // 0.7's collide() deep-copies the whole model on every call (BVHShapeCollider's generic path)
  // and its contacts then point at the copy. With an identity mesh pose initialize() neither
  // copies nor modifies the model, so this const query stays free of shared mutable state.
  using Solver = fcl::detail::GJKSolver_libccd<double>;
  const Solver solver;
  fcl::detail::MeshShapeCollisionTraversalNode<fcl::AABBd, fcl::Sphered, Solver> node;
  fcl::Transform3d mesh_pose = fcl::Transform3d::Identity();
  if (!fcl::detail::initialize(node, *impl_->model, mesh_pose, sphere, sphere_pose, &solver,
                               request, result)) {
    throw std::runtime_error("FclMesh: FCL could not set up the sphere-mesh traversal");
  }
  fcl::detail::collide(&node);

  std::vector<int> ids;
  ids.reserve(result.numContacts());
  for (std::size_t i = 0; i < result.numContacts(); ++i) {
    const auto& c = result.getContact(i);
    // FCL reports the mesh as o1 whatever the argument order (docs/ARCHITECTURE.md); check rather
    // than assume, and never trust an id outside the mesh.
    const int id = c.o1 == impl_->model.get()    ? c.b1
                   : c.o2 == impl_->model.get()  ? c.b2
                   : c.b1 != fcl::Contactd::NONE ? c.b1
                                                 : c.b2;
    if (id >= 0 && static_cast<std::size_t>(id) < impl_->triangle_count) ids.push_back(id);
  }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  return ids;
}

std::optional<double> FclMesh::sphere_time_of_contact(const Eigen::Vector3d& from,
                                                      const Eigen::Vector3d& to,
                                                      double radius) const {
  const fcl::Sphered sphere(radius);
  const fcl::Transform3d mesh_pose = fcl::Transform3d::Identity();
  const fcl::Transform3d begin{fcl::Translation3d(from)}, end{fcl::Translation3d(to)};
  fcl::ContinuousCollisionRequestd request;
  request.ccd_motion_type = fcl::CCDM_TRANS;
  request.ccd_solver_type = fcl::CCDC_NAIVE;
  request.num_max_iterations = 64;
  request.gjk_solver_type = fcl::GST_LIBCCD;
  request.toc_err = 1e-6;
  fcl::ContinuousCollisionResultd result;
  fcl::continuousCollide(impl_->model.get(), mesh_pose, mesh_pose, &sphere, begin, end, request,
                         result);
  if (!result.is_collide) return std::nullopt;
  return result.time_of_contact;
}

}  // namespace hvss::collision
