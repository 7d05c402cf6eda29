// The insert-spring and deformable-model methods on a soft block pressed by a sphere tool and
// released: springs come and go with the contact, the tool force is minus the forces put on the
// tissue, the tissue returns to rest, the deformable-model force matches the applied contact
// force at equilibrium, and nothing turns NaN for any pairing of the methods.

#include "common/mesh/boundary_surface.h"
#include "server/collision/preprocessing.h"
#include "server/deformation/insert_spring_deformation.h"
#include "server/loop/simulation.h"
#include "server/response/deformable_model_force.h"
#include "server/response/insert_spring_force.h"
#include "tests/unit/tissue/box_mesh.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace {

using Eigen::Vector3d;
namespace def = hvss::deformation;
namespace rsp = hvss::response;

constexpr double kRadius = 0.004;  // tool sphere (m)
constexpr double kTop = 0.01;      // block top (m)
constexpr double kPeriod = 0.002;  // server step = tissue step (s)
constexpr double kDepth = 0.002;   // how far the tool centre goes below first touch (m)

// A 20 x 20 x 10 mm block of 4 x 4 x 2 cubes (5 tets each), kidney-class tissue, fixed at its
// bottom; one collision surface.
hvss::scene::TissueScene make_block() {
  auto mesh = hvss::tissue::testing::make_box_mesh(4, 4, 2, {0.02, 0.02, kTop});
  const auto boundary = hvss::mesh::extract_boundary(mesh);
  hvss::tissue::BodySpec body;
  body.name = "block";
  body.mesh = mesh;
  body.surface = boundary.triangles;
  body.material = {1050, 1e4, 0.45, 0.01};
  for (std::size_t i = 0; i < mesh.points.size(); ++i) {
    if (mesh.points[i].z() < 1e-9) body.fixed_nodes.push_back(static_cast<hvss::mesh::Index>(i));
  }
  hvss::tissue::MassPointModel model({std::move(body)}, {},
                                     hvss::tissue::IntegratorKind::implicit_euler);
  hvss::collision::CollisionWorld world;
  world.add_surface("block", model.positions(), boundary.triangles);
  hvss::scene::SurfaceTable surfaces{{"block", 0, boundary.triangles}};
  const Vector3d start(0.0105, 0.0095, kTop + kRadius + 0.001);
  return {std::move(model), std::move(world), std::move(surfaces), {kRadius, start, {}}};
}

// Down to kDepth below first touch in 0.3 s, hold 0.5 s, back up in 0.3 s, then wait.
Vector3d press_path(double t) {
  const Vector3d up(0.0105, 0.0095, kTop + kRadius + 0.001);
  const Vector3d down(0.0105, 0.0095, kTop + kRadius - kDepth);
  if (t < 0.3) return up + (down - up) * (t / 0.3);
  if (t < 0.8) return down;
  if (t < 1.1) return down + (up - down) * ((t - 0.8) / 0.3);
  return up;
}
constexpr double kPathEnd = 3.0;

double max_displacement(const hvss::tissue::MassPointModel& m) {
  double d = 0;
  for (int i = 0; i < m.node_count(); ++i) {
    d = std::max(d, (m.positions()[i] - m.rest_positions()[i]).norm());
  }
  return d;
}

// A penalty load of its own (not the project's penalty method, which evolves separately): each
// contact pushes the tissue with k d n, split over its triangle's nodes by the barycentric
// weights; total() is the force on the tool, minus the sum of what the tissue received.
class TestPenalty final : public def::DeformationMethod {
 public:
  explicit TestPenalty(double k) : k_(k) {}
  std::string_view name() const override { return "test_penalty"; }
  void apply(const def::ContactFrame& frame, hvss::tissue::MassPointModel& /*model*/,
             def::ContactLoads& loads) override {
    total_.setZero();
    for (const auto& c : frame.contacts) {
      const Vector3d f = k_ * c.depth * c.normal;
      total_ += f;
      const auto& tri = (*frame.surfaces)[c.surface].triangles[c.triangle];
      for (int k = 0; k < 3; ++k) loads.add(tri[k], -c.barycentric[k] * f);
    }
  }
  const Vector3d& total() const { return total_; }
  // Its loads are constant over the step (no stiffness): the reaction is minus their sum.
  def::ContactReaction contact_reaction() const override { return {total_, std::nullopt}; }

 private:
  double k_;
  Vector3d total_{0, 0, 0};
};

// The server step of loop/simulation.cc, with the method objects in the test's hands.
class Stepper {
 public:
  Stepper(hvss::scene::TissueScene& t, def::DeformationMethod& d, rsp::ForceMethod& f)
      : t_(t), d_(d), f_(f), loads_(t.model.node_count()), previous_(t.tool.start) {}

  Vector3d step(const Vector3d& target) {
    auto pre = hvss::collision::preprocess(t_.world, previous_, target, {kRadius, 10, 1e-4});
    frame_ = def::ContactFrame{target, kRadius, pre.first_contact, std::move(pre.contacts),
                               &t_.surfaces};
    d_.apply(frame_, t_.model, loads_);
    loads_.commit(t_.model);
    t_.model.step(kPeriod);
    t_.world.update(0, t_.model.positions());
    previous_ = target;
    return f_.tool_force(frame_, t_.model);
  }
  const def::ContactFrame& frame() const { return frame_; }

 private:
  hvss::scene::TissueScene& t_;
  def::DeformationMethod& d_;
  rsp::ForceMethod& f_;
  def::ContactLoads loads_;
  Vector3d previous_;
  def::ContactFrame frame_;
};

TEST(BlockPress, InsertSpringPressAndRelease) {
  auto block = make_block();
  def::InsertSpringSettings settings;  // 20 N/m per spring, 1 mm release, 64 springs
  def::InsertSpringDeformation deformation(settings);
  rsp::InsertSpringForce force(settings);
  Stepper stepper(block, deformation, force);

  bool inserted_with_first_contact = false;
  int max_springs = 0;
  double peak_force = 0, peak_displacement = 0, worst_mismatch = 0;
  double force_at_hold_end = 0;
  for (int n = 1; n * kPeriod <= kPathEnd + 1e-9; ++n) {
    const double t = n * kPeriod;
    const Vector3d f = stepper.step(press_path(t));
    ASSERT_TRUE(block.model.finite()) << "t = " << t;
    ASSERT_TRUE(f.allFinite()) << "t = " << t;
    const int count = static_cast<int>(deformation.springs().springs().size());
    if (stepper.frame().first_contact && count > 0) inserted_with_first_contact = true;
    max_springs = std::max(max_springs, count);
    // Both instances hold the same springs; the tool force is minus the forces on the tissue.
    ASSERT_EQ(force.springs().springs().size(), deformation.springs().springs().size());
    worst_mismatch = std::max(worst_mismatch, (f + deformation.last_applied_total()).norm());
    peak_force = std::max(peak_force, f.norm());
    peak_displacement = std::max(peak_displacement, max_displacement(block.model));
    if (std::abs(t - 0.798) < 1e-9) force_at_hold_end = f.z();
  }
  EXPECT_TRUE(inserted_with_first_contact);
  EXPECT_GE(max_springs, 1);
  EXPECT_LE(max_springs, settings.max_springs);
  EXPECT_LT(worst_mismatch, 1e-12 * peak_force);
  // While pressed the force on the tool points out of the block (+z).
  EXPECT_GT(force_at_hold_end, 0.1 * peak_force);
  EXPECT_GT(peak_displacement, 0.5e-3);
  // After withdrawal: no springs, no force, the tissue back at rest.
  EXPECT_TRUE(deformation.springs().springs().empty());
  EXPECT_TRUE(force.springs().springs().empty());
  EXPECT_LT(max_displacement(block.model), 0.01 * peak_displacement);
  std::printf(
      "insert spring: peak |F| %.4f N, hold-end Fz %.4f N, %d springs, peak disp %.3f mm, "
      "final disp %.2e mm\n",
      peak_force, force_at_hold_end, max_springs, 1e3 * peak_displacement,
      1e3 * max_displacement(block.model));
}

TEST(BlockPress, DeformableModelForceBalancesThePenaltyContactAtEquilibrium) {
  auto block = make_block();
  TestPenalty deformation(100);
  rsp::DeformableModelForce force;
  Stepper stepper(block, deformation, force);
  // Press and hold for 3 s: the block settles under the penalty load.
  Vector3d f = Vector3d::Zero();
  for (int n = 1; n * kPeriod <= 3.3 + 1e-9; ++n) {
    f = stepper.step(press_path(std::min(n * kPeriod, 0.5)));
    ASSERT_TRUE(f.allFinite());
  }
  ASSERT_TRUE(stepper.frame().in_contact());
  const Vector3d applied = deformation.total();
  EXPECT_GT(f.z(), 0) << "out of the tissue";
  EXPECT_GT(f.z(), 0.9 * f.norm());
  EXPECT_LT((f - applied).norm(), 0.02 * applied.norm())
      << "deformable " << f.transpose() << " vs applied " << applied.transpose();
  std::printf("deformable model at equilibrium: %.5f N vs applied %.5f N\n", f.norm(),
              applied.norm());
}

// Every pairing that involves one of the new methods, through the real server step.
struct Pairing {
  hvss::v1::DeformationMethod deformation;
  hvss::v1::ForceMethod force;
};

class MethodPairing : public testing::TestWithParam<Pairing> {};

TEST_P(MethodPairing, PressAndWithdrawStaysFiniteAndEndsWithoutForce) {
  hvss::v1::Scene scene;
  scene.mutable_methods()->set_deformation(GetParam().deformation);
  scene.mutable_methods()->set_force(GetParam().force);
  scene.mutable_methods()->set_penalty_stiffness_n_per_m(300);
  scene.mutable_backtracking()->set_step_amount(10);
  scene.mutable_backtracking()->set_epsilon(1e-4);
  scene.mutable_timing()->set_server_rate_hz(1 / kPeriod);
  scene.mutable_timing()->set_tissue_dt_s(kPeriod);
  hvss::loop::Simulation sim(scene, make_block());
  double peak = 0, peak_displacement = 0;
  hvss::loop::StepResult r;
  for (int n = 1; n * kPeriod <= kPathEnd + 1e-9; ++n) {
    r = sim.step(press_path(n * kPeriod));
    ASSERT_TRUE(r.finite) << "t = " << r.time;
    ASSERT_TRUE(r.force.allFinite());
    if (r.contact) {
      EXPECT_GE(r.force.z(), -1e-3 * std::max(peak, 1e-3)) << "t = " << r.time;
    }
    peak = std::max(peak, r.force.norm());
    peak_displacement = std::max(peak_displacement, max_displacement(sim.tissue().model));
  }
  EXPECT_GT(peak, 0.01);
  EXPECT_TRUE(r.force.isZero());
  EXPECT_LT(max_displacement(sim.tissue().model), 0.01 * peak_displacement);
  std::printf("%s + %s: peak |F| %.4f N, peak disp %.3f mm\n",
              std::string(sim.deformation_name()).c_str(), std::string(sim.force_name()).c_str(),
              peak, 1e3 * peak_displacement);
}

// Test names from the enum names: DEFORMATION_INSERT_SPRING with FORCE_PENALTY is
// InsertSpring_PenaltyForce.
std::string pairing_name(const testing::TestParamInfo<Pairing>& info) {
  const auto camel = [](const std::string& enum_name) {
    std::string out;
    bool word_start = true;
    for (const char c : enum_name.substr(enum_name.find('_') + 1)) {
      if (c == '_') {
        word_start = true;
        continue;
      }
      out += word_start || c < 'A' || c > 'Z' ? c : static_cast<char>(c - 'A' + 'a');
      word_start = false;
    }
    return out;
  };
  return camel(hvss::v1::DeformationMethod_Name(info.param.deformation)) + "_" +
         camel(hvss::v1::ForceMethod_Name(info.param.force)) + "Force";
}

INSTANTIATE_TEST_SUITE_P(
    NewMethods, MethodPairing,
    testing::Values(Pairing{hvss::v1::DEFORMATION_INSERT_SPRING, hvss::v1::FORCE_INSERT_SPRING},
                    Pairing{hvss::v1::DEFORMATION_INSERT_SPRING, hvss::v1::FORCE_DEFORMABLE_MODEL},
                    Pairing{hvss::v1::DEFORMATION_INSERT_SPRING, hvss::v1::FORCE_PENALTY},
                    Pairing{hvss::v1::DEFORMATION_PENALTY, hvss::v1::FORCE_INSERT_SPRING},
                    Pairing{hvss::v1::DEFORMATION_PENALTY, hvss::v1::FORCE_DEFORMABLE_MODEL}),
    pairing_name);

}  // namespace
