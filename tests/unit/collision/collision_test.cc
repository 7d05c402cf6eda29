// Unit tests of the preprocessing step's collision stage: geometry primitives, Algorithm I
// (backtracking), contacts, refit, point-in-mesh and the continuous (swept) check.

#include "server/collision/backtracking.h"
#include "server/collision/collision_world.h"
#include "server/collision/fcl_mesh.h"
#include "server/collision/triangle_geometry.h"
#include "server/collision/triangle_surface.h"
#include "tests/unit/collision/test_meshes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <vector>

namespace hvss::collision {
namespace {

using Eigen::Vector3d;
using test::box_surface;
using test::icosphere;
using test::SurfaceMesh;

constexpr double kBigR = 0.05;  // tissue sphere radius (m)
constexpr int kIcoN = 16;       // 20 * 16^2 = 5120 triangles
// An inscribed polyhedron lies inside the analytic sphere by at most its sagitta; with n = 16 it
// is ~5.1e-5 m (measured by InscribedSagIsSmall below), so analytic comparisons allow 6e-5 m.
constexpr double kSag = 6e-5;

Vector3d random_unit(std::mt19937& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Vector3d v(g(rng), g(rng), g(rng));
  return v.normalized();
}

Vector3d random_in_box(std::mt19937& rng, const Vector3d& lo, const Vector3d& hi) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  return lo + Vector3d(u(rng), u(rng), u(rng)).cwiseProduct(hi - lo);
}

CollisionWorld world_of(const SurfaceMesh& m, const char* name = "tissue") {
  CollisionWorld w;
  w.add_surface(name, m.points, m.triangles);
  return w;
}

double brute_force_distance(const SurfaceMesh& m, const Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& t : m.triangles) {
    const auto cp =
        geometry::closest_point_on_triangle(p, m.points[t[0]], m.points[t[1]], m.points[t[2]]);
    best = std::min(best, (cp.point - p).norm());
  }
  return best;
}

// ---------------------------------------------------------------- geometry primitives

TEST(TriangleGeometry, ClosestPointBeatsDenseSampling) {
  std::mt19937 rng(1);
  for (int trial = 0; trial < 200; ++trial) {
    const Vector3d a = random_in_box(rng, -Vector3d::Ones(), Vector3d::Ones());
    const Vector3d b = random_in_box(rng, -Vector3d::Ones(), Vector3d::Ones());
    const Vector3d c = random_in_box(rng, -Vector3d::Ones(), Vector3d::Ones());
    const Vector3d p = random_in_box(rng, -2 * Vector3d::Ones(), 2 * Vector3d::Ones());
    const auto cp = geometry::closest_point_on_triangle(p, a, b, c);
    EXPECT_NEAR(cp.barycentric.sum(), 1.0, 1e-12);
    EXPECT_GE(cp.barycentric.minCoeff(), -1e-12);
    EXPECT_LT(
        (cp.barycentric[0] * a + cp.barycentric[1] * b + cp.barycentric[2] * c - cp.point).norm(),
        1e-12);
    const double d = (cp.point - p).norm();
    constexpr int kN = 60;
    for (int i = 0; i <= kN; ++i) {
      for (int j = 0; i + j <= kN; ++j) {
        const Vector3d q = a + (b - a) * i / kN + (c - a) * j / kN;
        ASSERT_LE(d, (q - p).norm() + 1e-12);
      }
    }
  }
  // Zero-area triangle (collinear vertices) must not produce NaN.
  const auto cp = geometry::closest_point_on_triangle(Vector3d(0, 1, 0), Vector3d(0, 0, 0),
                                                      Vector3d(1, 0, 0), Vector3d(2, 0, 0));
  EXPECT_TRUE(cp.point.allFinite());
  EXPECT_NEAR(cp.point.norm(), 0.0, 1e-12);
}

TEST(TriangleGeometry, SphereTimeOfImpactIsFirstTouch) {
  std::mt19937 rng(2);
  int hits = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Vector3d a = random_in_box(rng, -Vector3d::Ones(), Vector3d::Ones());
    const Vector3d b = random_in_box(rng, -Vector3d::Ones(), Vector3d::Ones());
    const Vector3d c = random_in_box(rng, -Vector3d::Ones(), Vector3d::Ones());
    const Vector3d from = random_in_box(rng, -3 * Vector3d::Ones(), 3 * Vector3d::Ones());
    const Vector3d to = random_in_box(rng, -3 * Vector3d::Ones(), 3 * Vector3d::Ones());
    const double r = 0.3;
    const auto dist = [&](double t) {
      const Vector3d p = from + t * (to - from);
      return (geometry::closest_point_on_triangle(p, a, b, c).point - p).norm();
    };
    const auto toi = geometry::sphere_triangle_toi(from, to, r, a, b, c);
    // Sampled: the first sample closer than r must come at or after the time of impact.
    constexpr int kSamples = 4000;
    std::optional<int> first_in;
    for (int k = 0; k <= kSamples; ++k) {
      if (dist(static_cast<double>(k) / kSamples) < r) {
        first_in = k;
        break;
      }
    }
    if (first_in) {
      ASSERT_TRUE(toi.has_value()) << "trial " << trial;
      EXPECT_LE(*toi, static_cast<double>(*first_in) / kSamples + 1e-12);
      if (*first_in > 0) {
        EXPECT_GE(*toi, static_cast<double>(*first_in - 1) / kSamples - 1e-12);
      }
      ++hits;
    }
    if (toi && *toi > 0.0) {
      EXPECT_NEAR(dist(*toi), r, 1e-9) << "trial " << trial;
    }
  }
  EXPECT_GT(hits, 10);  // the random set exercises real contacts
}

TEST(TestMeshes, InscribedSagIsSmall) {
  const SurfaceMesh m = icosphere(Vector3d::Zero(), kBigR, kIcoN);
  EXPECT_EQ(m.triangles.size(), 20u * kIcoN * kIcoN);
  const TriangleSurface g(m.points, m.triangles);
  EXPECT_TRUE(g.closed());
  EXPECT_GT(g.orientation(), 0.0);
  double min_dist = kBigR;
  for (const auto& t : m.triangles) {
    const auto cp = geometry::closest_point_on_triangle(Vector3d::Zero(), m.points[t[0]],
                                                        m.points[t[1]], m.points[t[2]]);
    min_dist = std::min(min_dist, cp.point.norm());
  }
  EXPECT_LT(kBigR - min_dist, kSag);
  const SurfaceMesh b = box_surface(Vector3d::Zero(), Vector3d::Ones(), 3);
  EXPECT_EQ(b.triangles.size(), 12u * 9u);
  EXPECT_EQ(b.points.size(), 8u + 12u * 2u + 6u * 4u);
  EXPECT_TRUE(TriangleSurface(b.points, b.triangles).closed());
}

// ---------------------------------------------------------------- Algorithm I

// A thick slab: top face z = 0, 0.2 m wide, 5 cm thick. A sphere tool coming from above first
// touches when its centre is at z = r.
struct SlabScene {
  SurfaceMesh mesh = box_surface(Vector3d(-0.1, -0.1, -0.05), Vector3d(0.1, 0.1, 0.0), 8);
  CollisionWorld world = world_of(mesh, "slab");
  double r = 0.005;
  Vector3d last_free{0.01, 0.02, 0.03};
  Vector3d colliding{0.013, 0.017, -0.0123};
  Vector3d first_contact() const {  // analytic: where the centre's z reaches r along the motion
    const double s = (r - colliding.z()) / (last_free.z() - colliding.z());
    return colliding + s * (last_free - colliding);
  }
};

TEST(Backtracking, IteratesAlgorithmIAsPrinted) {
  // An analytic half-space IsInside (z < 0.3) on the segment colliding (z = 0) -> last_free
  // (z = 1): the queried positions must be Algorithm I's currentPos sequence, computed here
  // independently: currentPos += inside * 1/2^step * moveDir.
  const Vector3d last_free(0, 0, 1);
  const Vector3d colliding(0, 0, 0);
  std::vector<Vector3d> queried;
  const auto is_inside = [&](const Vector3d& p) {
    queried.push_back(p);
    return p.z() < 0.3;
  };
  const auto res = backtrack(last_free, colliding, is_inside, 8, 0.0);
  EXPECT_EQ(res.steps, 7);  // while step < stepAmount: steps 1..7

  std::vector<Vector3d> expected;
  Vector3d current = colliding;
  const Vector3d move_dir = last_free - colliding;
  for (int step = 1; step < 8; ++step) {
    expected.push_back(current);
    const double inside = current.z() < 0.3 ? 1.0 : -1.0;
    current += inside * std::ldexp(1.0, -step) * move_dir;
  }
  expected.push_back(current);  // our extra test of the paper's (untested) return value
  ASSERT_EQ(queried.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_LT((queried[i] - expected[i]).norm(), 1e-15) << "query " << i;
  }
  // Paper's answer is `current`; ours is the nearest tested outside point, within 1/2^7.
  EXPECT_FALSE(res.position.z() < 0.3);
  EXPECT_LE(res.position.z() - 0.3, std::ldexp(1.0, -7));
}

TEST(Backtracking, SlabErrorHalvesEveryStep) {
  SlabScene s;
  const auto is_inside = [&](const Vector3d& p) { return s.world.sphere_penetrates(p, s.r); };
  ASSERT_FALSE(is_inside(s.last_free));
  ASSERT_TRUE(is_inside(s.colliding));
  const double move = (s.last_free - s.colliding).norm();
  const Vector3d truth = s.first_contact();
  for (int n = 1; n <= 12; ++n) {
    // stepAmount = n + 1 runs exactly n iterations of Algorithm I.
    const auto res = backtrack(s.last_free, s.colliding, is_inside, n + 1, 0.0);
    EXPECT_EQ(res.steps, n);
    const double err = (res.position - truth).norm();
    EXPECT_LE(err, move / std::ldexp(1.0, n) + 1e-12) << "n = " << n;
    EXPECT_FALSE(is_inside(res.position)) << "n = " << n;
    // The result is on the motion segment, on the free side of the contact.
    EXPECT_GE(res.position.z(), truth.z() - 1e-12);
  }
}

TEST(Backtracking, EpsilonIsRelativeToTheMove) {
  SlabScene s;
  const auto is_inside = [&](const Vector3d& p) { return s.world.sphere_penetrates(p, s.r); };
  const double move = (s.last_free - s.colliding).norm();
  // timeFactor = 1/2^step <= 1e-3 first at step 10, whatever the length of the move.
  const auto res = backtrack(s.last_free, s.colliding, is_inside, 100, 1e-3);
  EXPECT_EQ(res.steps, 10);
  EXPECT_TRUE(res.converged);
  EXPECT_LE((res.position - s.first_contact()).norm(), 1e-3 * move + 1e-12);
  // Run out of steps before epsilon: not converged, but still outside.
  const auto short_run = backtrack(s.last_free, s.colliding, is_inside, 4, 1e-3);
  EXPECT_EQ(short_run.steps, 3);
  EXPECT_FALSE(short_run.converged);
  EXPECT_FALSE(is_inside(short_run.position));
}

TEST(Backtracking, EdgeCases) {
  SlabScene s;
  const auto is_inside = [&](const Vector3d& p) { return s.world.sphere_penetrates(p, s.r); };
  const Vector3d deep(0.0, 0.0, -0.02);
  const Vector3d deeper(0.0, 0.0, -0.03);

  // last_free itself inside: nothing free is known; it is returned, flagged not converged.
  const auto a = backtrack(deep, deeper, is_inside, 10, 1e-4);
  EXPECT_EQ(a.position, deep);
  EXPECT_FALSE(a.converged);

  // `colliding` is free (precondition broken): return it, do not step past it.
  const Vector3d above(0.0, 0.0, 0.02);
  const Vector3d above2(0.0, 0.0, 0.01);
  const auto b = backtrack(above, above2, is_inside, 10, 1e-4);
  EXPECT_EQ(b.position, above2);
  EXPECT_EQ(b.steps, 1);
  EXPECT_TRUE(b.converged);

  // step_amount <= 1: no iteration; the bracket is the whole move, its free end is last_free.
  const auto c = backtrack(s.last_free, s.colliding, is_inside, 1, 1e-4);
  EXPECT_EQ(c.steps, 0);
  EXPECT_EQ(c.position, s.last_free);
  EXPECT_FALSE(c.converged);

  // No motion at all.
  const auto d = backtrack(deep, deep, is_inside, 10, 1e-4);
  EXPECT_EQ(d.position, deep);
  EXPECT_FALSE(d.converged);
}

TEST(Backtracking, ToolNeverEndsInsideAfterPreprocessing) {
  std::mt19937 rng(3);
  const SurfaceMesh sphere = icosphere(Vector3d::Zero(), kBigR, 12);
  const SurfaceMesh slab = box_surface(Vector3d(0.1, -0.1, -0.05), Vector3d(0.3, 0.1, 0.0), 6);
  CollisionWorld world;
  world.add_surface("sphere", sphere.points, sphere.triangles);
  world.add_surface("slab", slab.points, slab.triangles);
  const double r = 0.004;
  const auto is_inside = [&](const Vector3d& p) { return world.sphere_penetrates(p, r); };
  const Vector3d lo(-0.1, -0.12, -0.1);
  const Vector3d hi(0.35, 0.12, 0.08);
  int runs = 0;
  while (runs < 400) {
    const Vector3d last_free = random_in_box(rng, lo, hi);
    const Vector3d colliding = last_free + 0.06 * random_unit(rng);
    if (is_inside(last_free) || !is_inside(colliding)) continue;
    ++runs;
    const auto res = backtrack(last_free, colliding, is_inside, 10, 1e-4);
    ASSERT_FALSE(is_inside(res.position)) << "run " << runs;
    EXPECT_EQ(res.steps, 9);
    // Both bodies are convex, so penetration along the motion is one interval: the point one
    // bracket width further along the motion is inside (the result is at the contact).
    const Vector3d forward = (colliding - last_free) * std::ldexp(1.0, -res.steps);
    EXPECT_TRUE(is_inside(res.position + forward * (1.0 + 1e-9))) << "run " << runs;
  }
}

// ---------------------------------------------------------------- contacts

TEST(CollisionWorld, ContactsMatchAnalyticSphereOutside) {
  const SurfaceMesh m = icosphere(Vector3d::Zero(), kBigR, kIcoN);
  const CollisionWorld w = world_of(m);
  std::mt19937 rng(4);
  const double r = 0.006;
  for (int trial = 0; trial < 50; ++trial) {
    const Vector3d dir = random_unit(rng);
    const double delta = 0.0005 + 0.002 * trial / 50.0;  // analytic penetration
    const Vector3d centre = (kBigR + r - delta) * dir;
    const auto contacts = w.sphere_contacts(centre, r);
    ASSERT_FALSE(contacts.empty());
    const Contact& deepest = contacts.front();
    EXPECT_NEAR(deepest.depth, delta, kSag);
    EXPECT_LE(deepest.depth, delta + 1e-12);  // the polyhedron is inside the analytic sphere
    EXPECT_GT(deepest.normal.dot(dir), 0.995);
    for (const Contact& c : contacts) {
      EXPECT_EQ(c.surface, 0);
      EXPECT_GE(c.depth, 0.0);
      EXPECT_LE(c.depth, deepest.depth);
      EXPECT_NEAR(c.normal.norm(), 1.0, 1e-12);
      EXPECT_NEAR(c.barycentric.sum(), 1.0, 1e-12);
      const auto& t = m.triangles[static_cast<std::size_t>(c.triangle)];
      const Vector3d p = c.barycentric[0] * m.points[t[0]] + c.barycentric[1] * m.points[t[1]] +
                         c.barycentric[2] * m.points[t[2]];
      EXPECT_LT((p - c.point).norm(), 1e-12);
      EXPECT_NEAR(c.depth, r - (centre - c.point).norm(), 1e-12);
      EXPECT_LT((c.normal - (centre - c.point).normalized()).norm(), 1e-12);  // towards the tool
      EXPECT_GT(c.normal.dot(c.point.normalized()), 0.0);                     // outward
    }
    // Against brute force: every triangle closer than r is reported, or shares its closest point
    // with a reported contact (merged at a shared vertex/edge).
    for (std::size_t t = 0; t < m.triangles.size(); ++t) {
      const auto& tri = m.triangles[t];
      const auto cp = geometry::closest_point_on_triangle(centre, m.points[tri[0]],
                                                          m.points[tri[1]], m.points[tri[2]]);
      if ((cp.point - centre).norm() >= r) continue;
      const bool reported = std::any_of(contacts.begin(), contacts.end(), [&](const Contact& c) {
        return c.triangle == static_cast<int>(t) || (c.point - cp.point).norm() < 1e-9;
      });
      EXPECT_TRUE(reported) << "triangle " << t;
    }
  }
  // A sphere just short of the surface: no contact, not penetrating.
  const Vector3d dir = Vector3d(1, 2, 3).normalized();
  EXPECT_TRUE(w.sphere_contacts((kBigR + r + 1e-4) * dir, r).empty());
  EXPECT_FALSE(w.sphere_penetrates((kBigR + r + 1e-4) * dir, r));
}

TEST(CollisionWorld, ContactsWithCentreInsideAreFlippedOutward) {
  const SurfaceMesh m = icosphere(Vector3d::Zero(), kBigR, kIcoN);
  const CollisionWorld w = world_of(m);
  std::mt19937 rng(5);
  const double r = 0.006;
  for (int trial = 0; trial < 30; ++trial) {
    const Vector3d dir = random_unit(rng);
    // Centre 3 mm under the surface: depth = r + distance ~ 9 mm, normal still outward.
    const Vector3d centre = (kBigR - 0.003) * dir;
    const auto contacts = w.sphere_contacts(centre, r);
    ASSERT_FALSE(contacts.empty());
    EXPECT_NEAR(contacts.front().depth, r + 0.003, kSag);
    EXPECT_GE(contacts.front().depth, r + 0.003 - 1e-12 - kSag);
    EXPECT_GT(contacts.front().normal.dot(dir), 0.995);
    for (const Contact& c : contacts) {
      EXPECT_GT(c.depth, r);
      EXPECT_NEAR(c.depth, r + (c.point - centre).norm(), 1e-12);
      // Flipped: from the centre out through the surface point, so still outward.
      EXPECT_LT((c.normal - (c.point - centre).normalized()).norm(), 1e-12);
      EXPECT_GT(c.normal.dot(c.point.normalized()), 0.0);
    }
  }
}

TEST(CollisionWorld, SphereEntirelyInsideIsPenetratingThoughFclSeesNothing) {
  const SurfaceMesh m = icosphere(Vector3d::Zero(), kBigR, kIcoN);
  const CollisionWorld w = world_of(m);
  const double r = 0.005;
  const Vector3d centre(0.01, -0.005, 0.02);  // ~2.3 cm from the centre: 2.7 cm from the surface
  // FCL alone: only surfaces count, a shape wholly inside a closed mesh collides with nothing.
  const FclMesh fcl(m.points, m.triangles);
  EXPECT_TRUE(fcl.sphere_triangles(centre, r).empty());
  // Ours: IsInside is true, and the contact is the nearest way out, depth = r + distance.
  EXPECT_TRUE(w.point_inside(0, centre));
  EXPECT_TRUE(w.sphere_penetrates(centre, r));
  const auto contacts = w.sphere_contacts(centre, r);
  ASSERT_EQ(contacts.size(), 1u);
  const double dist = brute_force_distance(m, centre);
  EXPECT_NEAR(contacts[0].depth, r + dist, 1e-12);
  EXPECT_GT(contacts[0].normal.dot(centre.normalized()), 0.995);
  // FCL does see the surface when the sphere crosses it.
  EXPECT_FALSE(fcl.sphere_triangles(Vector3d(kBigR, 0, 0), r).empty());
}

TEST(CollisionWorld, InwardWoundSurfaceStillGivesOutwardNormals) {
  SurfaceMesh m = icosphere(Vector3d::Zero(), kBigR, 8);
  for (auto& t : m.triangles) std::swap(t[1], t[2]);
  const CollisionWorld w = world_of(m);
  const Vector3d dir = Vector3d(-1, 0.3, 0.2).normalized();
  const auto contacts = w.sphere_contacts((kBigR + 0.002) * dir, 0.004);
  ASSERT_FALSE(contacts.empty());
  EXPECT_GT(contacts.front().normal.dot(dir), 0.99);
  EXPECT_TRUE(w.point_inside(0, Vector3d(0.01, 0.0, 0.0)));
  EXPECT_FALSE(w.point_inside(0, Vector3d(0.06, 0.0, 0.0)));
  // Centre exactly on a vertex (distance 0): the face normal decides, still outward.
  const Vector3d on_vertex = m.points[0];
  const auto c0 = w.sphere_contacts(on_vertex, 0.001);
  ASSERT_FALSE(c0.empty());
  EXPECT_GT(c0.front().normal.dot(on_vertex.normalized()), 0.9);
}

TEST(CollisionWorld, RefitGivesContactsAtTheNewPlace) {
  const SurfaceMesh m = icosphere(Vector3d::Zero(), kBigR, 10);
  // Triangles index a larger global node array (other bodies' nodes first).
  constexpr int kOffset = 7;
  std::vector<Vector3d> global(kOffset, Vector3d(9, 9, 9));
  global.insert(global.end(), m.points.begin(), m.points.end());
  std::vector<mesh::Triangle> tris = m.triangles;
  for (auto& t : tris) {
    for (auto& i : t) i += kOffset;
  }
  CollisionWorld w;
  const int id = w.add_surface("kidney", global, tris);

  // Deform: translate, stretch, ripple (a large deformation the BVHs must only refit).
  SurfaceMesh moved = m;
  for (auto& p : moved.points) {
    p = Vector3d(1.2 * p.x(), p.y(), 0.9 * p.z()) + Vector3d(0.01, -0.02, 0.005) +
        0.002 * Vector3d(std::sin(37 * p.x()), std::cos(23 * p.y()), std::sin(17 * p.z()));
  }
  for (std::size_t i = 0; i < moved.points.size(); ++i) global[kOffset + i] = moved.points[i];
  const Vector3d probe = Vector3d(0.01, -0.02, 0.005) + Vector3d(1.2 * kBigR + 0.001, 0, 0);
  EXPECT_TRUE(w.sphere_contacts(probe, 0.004).empty());  // the old shape is not there
  w.update(id, global);
  const CollisionWorld fresh = world_of(moved);

  std::mt19937 rng(6);
  int with_contacts = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Vector3d c =
        random_in_box(rng, Vector3d(-0.07, -0.08, -0.06), Vector3d(0.09, 0.06, 0.06));
    const double r = 0.003 + 0.01 * (trial % 5) / 5.0;
    const auto a = w.sphere_contacts(c, r);
    const auto b = fresh.sphere_contacts(c, r);
    ASSERT_EQ(a.size(), b.size()) << "trial " << trial;
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].triangle, b[i].triangle);
      EXPECT_NEAR(a[i].depth, b[i].depth, 1e-12);
      EXPECT_LT((a[i].point - b[i].point).norm(), 1e-12);
      EXPECT_LT((a[i].normal - b[i].normal).norm(), 1e-9);
    }
    with_contacts += a.empty() ? 0 : 1;
    EXPECT_EQ(w.sphere_penetrates(c, r), !a.empty());  // IsInside agrees with the contacts
    EXPECT_EQ(w.sphere_penetrates(c, r), fresh.sphere_penetrates(c, r));
    EXPECT_EQ(w.point_inside(id, c), fresh.point_inside(0, c));
    const Vector3d to = c + 0.03 * random_unit(rng);
    const auto sa = w.sweep(c, to, r);
    const auto sb = fresh.sweep(c, to, r);
    ASSERT_EQ(sa.has_value(), sb.has_value());
    if (sa) {
      EXPECT_NEAR(*sa, *sb, 1e-12);
    }
  }
  EXPECT_GT(with_contacts, 20);
  EXPECT_FALSE(w.sphere_contacts(probe, 0.004).empty());  // now it is
}

// ---------------------------------------------------------------- point-in-mesh

TEST(CollisionWorld, PointInsideMatchesAnalyticSphereAndBox) {
  const SurfaceMesh sphere = icosphere(Vector3d(0.01, 0.02, -0.01), kBigR, kIcoN);
  const Vector3d lo(-0.04, -0.03, -0.02);
  const Vector3d hi(0.05, 0.03, 0.01);
  const SurfaceMesh box = box_surface(lo, hi, 5);
  CollisionWorld w;
  const int s = w.add_surface("sphere", sphere.points, sphere.triangles);
  const int b = w.add_surface("box", box.points, box.triangles);
  std::mt19937 rng(7);
  int inside_sphere = 0;
  int inside_box = 0;
  for (int i = 0; i < 5000; ++i) {
    const Vector3d p = random_in_box(rng, Vector3d::Constant(-0.08), Vector3d::Constant(0.08));
    const double rho = (p - Vector3d(0.01, 0.02, -0.01)).norm();
    if (std::abs(rho - kBigR) > kSag) {
      ASSERT_EQ(w.point_inside(s, p), rho < kBigR) << p.transpose();
      inside_sphere += rho < kBigR;
    }
    const bool in_box = (p.array() > lo.array()).all() && (p.array() < hi.array()).all();
    ASSERT_EQ(w.point_inside(b, p), in_box) << p.transpose();
    inside_box += in_box;
  }
  EXPECT_GT(inside_sphere, 500);
  EXPECT_GT(inside_box, 200);
}

TEST(TriangleSurface, DegenerateRaysFallBackConsistently) {
  const SurfaceMesh m = box_surface(-Vector3d::Ones(), Vector3d::Ones(), 4);
  const TriangleSurface g(m.points, m.triangles);
  EXPECT_TRUE(g.closed());
  EXPECT_GT(g.orientation(), 0.0);
  EXPECT_NEAR(g.enclosed_volume(), 8.0, 1e-12);
  // Lattice points: on the box's own grid lines and vertex planes, where rays are most likely to
  // graze edges; parity and the winding number must agree.
  for (int i = -6; i <= 6; ++i) {
    for (int j = -6; j <= 6; ++j) {
      for (int k = -6; k <= 6; ++k) {
        const Vector3d p = Vector3d(i, j, k) * 0.25;
        if ((p.cwiseAbs().array() == 1.0).any() && (p.cwiseAbs().array() <= 1.0).all()) {
          continue;  // on the surface itself
        }
        const bool expect = (p.cwiseAbs().array() < 1.0).all();
        ASSERT_EQ(g.contains(p), expect) << p.transpose();
        ASSERT_NEAR(g.winding_number(p), expect ? 1.0 : 0.0, 1e-9) << p.transpose();
      }
    }
  }
  // On the surface every ray starts on a triangle (degenerate) and the winding number jumps
  // (0 or 1 by rounding); either answer is acceptable, a hair off the surface is not.
  const Vector3d on_face(0.3, 0.1, 1.0);
  const bool on = g.contains(on_face);
  EXPECT_TRUE(on || !on);
  EXPECT_TRUE(g.contains(on_face - Vector3d(0, 0, 1e-9)));
  EXPECT_FALSE(g.contains(on_face + Vector3d(0, 0, 1e-9)));
}

TEST(TriangleSurface, OpenSurfaceIsReported) {
  SurfaceMesh m = icosphere(Vector3d::Zero(), 1.0, 2);
  m.triangles.pop_back();
  const TriangleSurface g(m.points, m.triangles);
  EXPECT_FALSE(g.closed());
  CollisionWorld w;
  EXPECT_NO_THROW(w.add_surface("open", m.points, m.triangles));
}

// ---------------------------------------------------------------- continuous check

TEST(CollisionWorld, SweepGivesAnalyticTimeOfImpact) {
  SlabScene s;
  // Straight down onto the top face from z = 0.03 to z = -0.01: touch when z = r.
  const Vector3d from(0.0, 0.0, 0.03);
  const Vector3d to(0.02, 0.0, -0.01);
  const auto toi = s.world.sweep(from, to, s.r);
  ASSERT_TRUE(toi.has_value());
  EXPECT_NEAR(*toi, (0.03 - s.r) / 0.04, 1e-12);
  // Missing the slab entirely; starting in contact.
  EXPECT_FALSE(s.world.sweep(Vector3d(0, 0, 0.03), Vector3d(0.05, 0, 0.02), s.r).has_value());
  EXPECT_EQ(s.world.sweep(Vector3d(0, 0, 0.001), Vector3d(0, 0, 0.03), s.r), 0.0);
  // Exactly touching (centre at z = r, as backtracking can leave it): moving away or sliding is
  // free, moving closer is a contact at t = 0.
  const Vector3d touching(0.0, 0.0, s.r);
  EXPECT_FALSE(s.world.sphere_penetrates(touching, s.r));
  EXPECT_FALSE(s.world.sweep(touching, touching + Vector3d(0, 0, 0.01), s.r).has_value());
  EXPECT_FALSE(s.world.sweep(touching, touching + Vector3d(0.01, 0, 0), s.r).has_value());
  EXPECT_EQ(s.world.sweep(touching, touching - Vector3d(0, 0, 0.01), s.r), 0.0);

  // Against sampling on the curved surface.
  const SurfaceMesh m = icosphere(Vector3d::Zero(), kBigR, kIcoN);
  const CollisionWorld w = world_of(m);
  std::mt19937 rng(8);
  int hits = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const Vector3d a = 0.08 * random_unit(rng);
    const Vector3d b = 0.03 * random_unit(rng);
    const double r = 0.004;
    const auto t = w.sweep(a, b, r);
    constexpr int kSamples = 2000;
    std::optional<int> first_in;
    for (int k = 0; k <= kSamples && !first_in; ++k) {
      if (w.sphere_penetrates(a + (b - a) * k / kSamples, r)) first_in = k;
    }
    ASSERT_TRUE(first_in.has_value());  // b is inside the tissue
    ASSERT_TRUE(t.has_value());
    EXPECT_LE(*t, static_cast<double>(*first_in) / kSamples + 1e-12);
    EXPECT_GE(*t, static_cast<double>(*first_in - 1) / kSamples - 1e-12);
    EXPECT_NEAR(brute_force_distance(m, a + *t * (b - a)), r, 1e-9);
    ++hits;
  }
  EXPECT_EQ(hits, 40);
}

TEST(CollisionWorld, ThinPartCrossedInOneStepIsOnlySeenBySweep) {
  // A 2 mm membrane, a 1 mm tool, a 12 mm step straight through it: the tool starts 5 mm above
  // the membrane and ends 5 mm below it, so both end positions are free.
  const SurfaceMesh membrane =
      box_surface(Vector3d(-0.05, -0.05, -0.001), Vector3d(0.05, 0.05, 0.001), 10);
  const CollisionWorld w = world_of(membrane, "membrane");
  const double r = 0.001;
  const Vector3d from(0.003, -0.002, 0.006);
  const Vector3d to(0.004, 0.001, -0.006);
  const auto is_inside = [&](const Vector3d& p) { return w.sphere_penetrates(p, r); };

  // 1. The discrete check (what runs at every server step) sees nothing at either end.
  EXPECT_FALSE(is_inside(from));
  EXPECT_FALSE(is_inside(to));
  EXPECT_TRUE(w.sphere_contacts(to, r).empty());

  // 2. Bisection cannot see it either: Algorithm I presumes `colliding` is inside. Handed a free
  //    end it returns that end unchanged, i.e. it lets the tool through the membrane.
  const auto blind = backtrack(from, to, is_inside, 10, 1e-4);
  EXPECT_EQ(blind.position, to);

  // 3. The continuous check reports the first contact: the centre reaches z = +2 mm (membrane top
  //    + r) at t = (6 - 2) / 12 = 1/3.
  const auto toi = w.sweep(from, to, r);
  ASSERT_TRUE(toi.has_value());
  EXPECT_NEAR(*toi, 1.0 / 3.0, 1e-12);

  // 4. What the pipeline must do (server/collision/preprocessing.cc): treat the motion as
  //    colliding at the swept time, i.e. take a position just past it as `colliding`, and
  //    backtrack from there. The result is the first-contact position, free, within the bracket.
  const Vector3d past = from + (*toi + 1e-3) * (to - from);
  ASSERT_TRUE(is_inside(past));
  const auto res = backtrack(from, past, is_inside, 12, 1e-6);
  EXPECT_FALSE(is_inside(res.position));
  const Vector3d first_contact = from + *toi * (to - from);
  EXPECT_LE((res.position - first_contact).norm(), (past - from).norm() * std::ldexp(1.0, -11));
  EXPECT_GT(res.position.z(), 0.001);  // on the near side of the membrane
}

// FCL's own continuous collision on the same membrane (fcl_mesh.h: naive solver; conservative
// advancement reports nothing for an AABB BVH): it sees the crossing too, at the time of contact
// the exact sweep computes.
TEST(CollisionWorld, FclContinuousCollisionSeesTheThinPartCrossing) {
  const SurfaceMesh membrane =
      box_surface(Vector3d(-0.05, -0.05, -0.001), Vector3d(0.05, 0.05, 0.001), 10);
  const FclMesh fcl(membrane.points, membrane.triangles);
  const double r = 0.001;
  const Vector3d from(0.003, -0.002, 0.006);
  const Vector3d to(0.004, 0.001, -0.006);
  const auto toc = fcl.sphere_time_of_contact(from, to, r);
  ASSERT_TRUE(toc.has_value());
  EXPECT_NEAR(*toc, 1.0 / 3.0, 1e-3);
  // A motion that stays above the membrane: no contact for FCL either.
  EXPECT_FALSE(fcl.sphere_time_of_contact(from, from + Vector3d(0.01, 0, 0), r).has_value());
  const CollisionWorld w = world_of(membrane, "membrane");
  EXPECT_NEAR(*toc, *w.sweep(from, to, r), 1e-3);
}

// ---------------------------------------------------------------- world management

TEST(CollisionWorld, ToolPairsSelectSurfaces) {
  const SurfaceMesh a = icosphere(Vector3d(-0.1, 0, 0), 0.03, 6);
  const SurfaceMesh b = icosphere(Vector3d(0.1, 0, 0), 0.03, 6);
  CollisionWorld w;
  const int ia = w.add_surface("a", a.points, a.triangles);
  const int ib = w.add_surface("b", b.points, b.triangles);
  EXPECT_EQ(w.surface_count(), 2);
  EXPECT_EQ(w.surface_name(ib), "b");
  const Vector3d on_b(0.1 + 0.03, 0, 0);
  ASSERT_FALSE(w.sphere_contacts(on_b, 0.005).empty());
  EXPECT_EQ(w.sphere_contacts(on_b, 0.005).front().surface, ib);
  w.set_tool_pairs({ia});
  EXPECT_TRUE(w.sphere_contacts(on_b, 0.005).empty());
  EXPECT_FALSE(w.sphere_penetrates(on_b, 0.005));
  EXPECT_FALSE(w.sweep(Vector3d(0.2, 0, 0), Vector3d(0.1, 0, 0), 0.005).has_value());
  EXPECT_TRUE(w.sphere_penetrates(Vector3d(-0.1, 0, 0), 0.005));  // inside a
  EXPECT_TRUE(w.point_inside(ib, Vector3d(0.1, 0, 0)));           // explicit queries still work
  EXPECT_THROW(w.set_tool_pairs({5}), std::out_of_range);
}

TEST(CollisionWorld, RejectsBadInputAndIsMovable) {
  const SurfaceMesh m = icosphere(Vector3d::Zero(), 0.03, 4);
  CollisionWorld w;
  EXPECT_THROW(w.add_surface("empty", m.points, {}), std::invalid_argument);
  std::vector<mesh::Triangle> bad = m.triangles;
  bad[0][0] = static_cast<mesh::Index>(m.points.size());
  EXPECT_THROW(w.add_surface("bad", m.points, bad), std::out_of_range);
  const int id = w.add_surface("ok", m.points, m.triangles);
  EXPECT_THROW(w.update(id, std::span(m.points).first(3)), std::out_of_range);
  EXPECT_THROW(w.update(id + 1, m.points), std::out_of_range);
  EXPECT_THROW(w.point_inside(-1, Vector3d::Zero()), std::out_of_range);

  CollisionWorld moved = std::move(w);
  EXPECT_TRUE(moved.sphere_penetrates(Vector3d::Zero(), 0.001));
  CollisionWorld assigned;
  assigned = std::move(moved);
  EXPECT_TRUE(assigned.point_inside(id, Vector3d::Zero()));
}

}  // namespace
}  // namespace hvss::collision
