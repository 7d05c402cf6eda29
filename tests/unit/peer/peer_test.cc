// The pure parts of hvss-bench peer: lumped masses, edges, Lamé parameters, the penetration
// measure, the press path, and the conversion of the body's arrays into a Bullet soft body
// (counts, positions, masses, fixed nodes and rest volumes kept).

#include "bench/hvss_bench/bullet_peer.h"
#include "bench/hvss_bench/peer_body.h"
#include "common/mesh/boundary_surface.h"

#include <BulletSoftBody/btSoftBody.h>
#include <gtest/gtest.h>

#include <cmath>

namespace hvss::bench {
namespace {

// The unit cube (edge `a`) in six tetrahedra around its diagonal 0-7 (vertex v at
// (v & 1, v >> 1 & 1, v >> 2 & 1) a), each positively oriented; the bottom face fixed.
PeerBody cube(double a) {
  PeerBody b;
  for (int v = 0; v < 8; ++v) {
    b.points.emplace_back(a * (v & 1), a * ((v >> 1) & 1), a * ((v >> 2) & 1));
  }
  const int paths[6][4] = {{0, 1, 3, 7}, {0, 1, 5, 7}, {0, 2, 3, 7},
                           {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 4, 6, 7}};
  for (const auto& p : paths) {
    mesh::Tet t{p[0], p[1], p[2], p[3]};
    const auto& x = b.points;
    if (mesh::signed_volume(x[t[0]], x[t[1]], x[t[2]], x[t[3]]) < 0) std::swap(t[2], t[3]);
    b.tets.push_back(t);
  }
  b.surface = mesh::extract_boundary(mesh::TetMesh{b.points, b.tets, {}}).triangles;
  for (const auto& p : b.points) b.fixed.push_back(p.z() == 0);
  b.material = {1000, 1e4, 0.45, 0.01};
  return b;
}

TEST(PeerBody, LumpedMassesSumToTheBodysMass) {
  const PeerBody b = cube(0.1);
  const auto m = lumped_masses(b);
  ASSERT_EQ(m.size(), 8u);
  double total = 0;
  for (double x : m) total += x;
  EXPECT_NEAR(total, 1000 * 0.1 * 0.1 * 0.1, 1e-12);
  // Vertices 0 and 7 are in all six tetrahedra, each of volume a^3 / 6.
  EXPECT_NEAR(m[0], 6 * 0.25 * 1000 * 1e-3 / 6, 1e-12);
}

TEST(PeerBody, UniqueEdgesOfTheCube) {
  // 12 cube edges, 6 face diagonals, 1 body diagonal.
  const auto edges = unique_edges(cube(1).tets);
  EXPECT_EQ(edges.size(), 19u);
  for (const auto& [lo, hi] : edges) EXPECT_LT(lo, hi);
}

TEST(PeerBody, LameParameters) {
  const Lame l = lame(1e4, 0.45);
  EXPECT_NEAR(l.mu, 1e4 / 2.9, 1e-9);
  EXPECT_NEAR(l.lambda, 1e4 * 0.45 / (1.45 * 0.1), 1e-8);
  EXPECT_THROW(lame(1e4, 0.5), std::invalid_argument);
}

TEST(PeerBody, SpherePenetrationOutsideInsideAndApart) {
  const PeerBody b = cube(0.1);
  const Eigen::Vector3d top_centre(0.05, 0.05, 0.1);
  const double r = 0.01;
  // Centre 4 mm above the top face: 6 mm in; 20 mm above: not touching.
  EXPECT_NEAR(sphere_penetration(b.points, b.surface, top_centre + Eigen::Vector3d(0, 0, 0.004), r),
              0.006, 1e-12);
  EXPECT_EQ(sphere_penetration(b.points, b.surface, top_centre + Eigen::Vector3d(0, 0, 0.02), r),
            0.0);
  // Centre 3 mm below the top face, inside the cube: radius + 3 mm.
  EXPECT_NEAR(sphere_penetration(b.points, b.surface, top_centre - Eigen::Vector3d(0, 0, 0.003), r),
              0.013, 1e-12);
}

TEST(PeerBody, PressPathTouchesPressesHoldsAndReturns) {
  const Eigen::Vector3d top(0.01, 0.02, 0.05), start(0.01, 0.02, 0.065);
  const PressTiming t;
  const auto path = press_path(start, top, 0.005, 0.004, t);
  EXPECT_TRUE(path.position(0).isApprox(start));
  EXPECT_NEAR(path.position(t.touch_s).z(), 0.055, 1e-12);
  EXPECT_NEAR(path.position(t.press_s).z(), 0.051, 1e-12);
  EXPECT_NEAR(path.position(0.5 * (t.press_s + t.hold_s)).z(), 0.051, 1e-12);
  EXPECT_TRUE(path.position(t.end_s).isApprox(start));
  EXPECT_DOUBLE_EQ(path.duration(), t.end_s);
}

TEST(BulletPeer, SoftBodyKeepsCountsPositionsMassesAndFixedNodes) {
  const PeerBody b = cube(0.1);
  btSoftBodyWorldInfo world;
  const auto psb = make_soft_body(world, b);
  ASSERT_EQ(psb->m_nodes.size(), 8);
  EXPECT_EQ(psb->m_tetras.size(), 6);
  EXPECT_EQ(psb->m_links.size(), 19);
  EXPECT_EQ(psb->m_faces.size(), static_cast<int>(b.surface.size()));
  const auto m = lumped_masses(b);
  double volume = 0;
  for (int t = 0; t < psb->m_tetras.size(); ++t) {
    EXPECT_GT(psb->m_tetras[t].m_element_measure, 0);
    volume += psb->m_tetras[t].m_element_measure;
    for (int k = 0; k < 4; ++k) {
      EXPECT_EQ(psb->m_tetras[t].m_n[k], &psb->m_nodes[b.tets[static_cast<std::size_t>(t)][k]]);
    }
  }
  EXPECT_NEAR(volume, 1e-3, 1e-9);  // single precision
  for (int i = 0; i < 8; ++i) {
    const auto& n = psb->m_nodes[i];
    const auto& p = b.points[static_cast<std::size_t>(i)];
    EXPECT_EQ(n.index, i);
    EXPECT_NEAR(n.m_x.x(), p.x(), 1e-7);
    EXPECT_NEAR(n.m_x.y(), p.y(), 1e-7);
    EXPECT_NEAR(n.m_x.z(), p.z(), 1e-7);
    if (b.fixed[static_cast<std::size_t>(i)]) {
      EXPECT_EQ(n.m_im, 0) << i;
    } else {
      EXPECT_NEAR(1 / n.m_im, m[static_cast<std::size_t>(i)],
                  1e-6 * m[static_cast<std::size_t>(i)]);
    }
  }
  // The faces are the boundary's triangles, in order and orientation.
  for (int f = 0; f < psb->m_faces.size(); ++f) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(psb->m_faces[f].m_n[k], &psb->m_nodes[b.surface[static_cast<std::size_t>(f)][k]]);
    }
  }
}

}  // namespace
}  // namespace hvss::bench
