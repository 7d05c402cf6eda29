// server/session/session.h on the paper's scene, no transport: a seat's tool enters with its first
// fresh command and leaves one lease after its last; only present seats get feedback, which echoes
// their command and carries the step's force and local contact model; the offline run through the
// core gives what stepping the simulation directly gives.
#include "server/session/session.h"

#include "common/scene/scene_loader.h"
#include "common/scene/scene_meshes.h"
#include "server/loop/press_path.h"
#include "server/scene/tissue_scene.h"
#include "server/session/offline_run.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace hvss::session {
namespace {

class SessionCore : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene_ = new v1::Scene(
        scene::load_scene(std::string(HVSS_SOURCE_DIR) + "/scenes/kidney_tumor.pbtxt"));
    meshes_ = new scene::SceneMeshes(scene::load_scene_meshes(*scene_));
  }
  static void TearDownTestSuite() {
    delete meshes_;
    delete scene_;
  }
  static v1::Scene* scene_;
  static scene::SceneMeshes* meshes_;
};
v1::Scene* SessionCore::scene_ = nullptr;
scene::SceneMeshes* SessionCore::meshes_ = nullptr;

constexpr std::int64_t kMs = 1'000'000;

TEST_F(SessionCore, SeatsJoinWithACommandAndLeaveAfterTheLease) {
  loop::Simulation sim(*scene_, scene::build_tissue_scene(*scene_, *meshes_), 2);
  Session session(sim, *scene_, {.lease_ns = 250 * kMs});
  const auto path = loop::press_tumour_path(sim.tissue());
  const auto period = static_cast<std::int64_t>(std::llround(sim.period() * 1e9));
  SeatCommand c;
  c.client_id = 9;
  std::vector<const SeatCommand*> newest{nullptr, nullptr};

  auto seats = session.step(newest, period);
  EXPECT_FALSE(seats[0].present);
  EXPECT_FALSE(seats[1].present);

  // Seat 1 drives; seat 0 stays empty.
  newest[1] = &c;
  std::int64_t now = period;
  bool touched = false;
  for (int k = 1; k <= 500; ++k) {
    now += period;
    c.seq = static_cast<std::uint64_t>(k);
    c.position = path.position(static_cast<double>(k) * sim.period());
    c.device_time_ns = c.receive_ns = now;
    seats = session.step(newest, now);
    EXPECT_EQ(seats[1].event, k == 1 ? SeatEvent::kJoined : SeatEvent::kNone);
    ASSERT_TRUE(seats[1].present);
    EXPECT_FALSE(seats[0].present);
    const Feedback& f = seats[1].feedback;
    EXPECT_EQ(f.seq, session.steps());
    EXPECT_EQ(f.command_seq, c.seq);
    EXPECT_EQ(f.command_device_time_ns, c.device_time_ns);
    EXPECT_EQ(f.driver_client_id, 9u);
    EXPECT_EQ(f.server_time_ns, now);
    EXPECT_EQ(f.force[2], seats[1].result.force.z());
    EXPECT_EQ(f.model.valid, seats[1].result.contact && seats[1].result.force.norm() > 1e-6);
    if (f.model.valid) {
      touched = true;
      EXPECT_GT(seats[1].normal_stiffness, 0.0);
      EXPECT_EQ(f.model.x_ref(), seats[1].result.tool);
    }
  }
  EXPECT_TRUE(touched) << "the path presses the tumour within 2 s";

  // No new command: present until the lease runs out, then withdrawn.
  const std::int64_t last = c.receive_ns;
  while (now - last < 250 * kMs) {
    now += period;
    seats = session.step(newest, now);
    if (now - last < 250 * kMs) {
      EXPECT_TRUE(seats[1].present);
    }
  }
  EXPECT_FALSE(seats[1].present);
  EXPECT_EQ(seats[1].event, SeatEvent::kLeft);
  EXPECT_EQ(session.seat(1).leaves, 1u);
  EXPECT_EQ(seats[1].result.force.norm(), 0.0);
}

// The offline run goes through the core: the same forces as stepping the simulation directly.
TEST_F(SessionCore, OfflineRunMatchesTheBareSimulation) {
  loop::Simulation direct(*scene_, scene::build_tissue_scene(*scene_, *meshes_));
  loop::Simulation through(*scene_, scene::build_tissue_scene(*scene_, *meshes_));
  const auto full = loop::press_tumour_path(direct.tissue());
  std::vector<loop::Waypoint> head;
  for (const auto& w : full.waypoints())
    if (w.time <= 2.0) head.push_back(w);
  const loop::Trajectory path(head);
  std::vector<Eigen::Vector3d> forces;
  run_offline(through, *scene_, path,
              [&](const loop::StepResult& r, double) { forces.push_back(r.force); });
  ASSERT_FALSE(forces.empty());
  for (std::size_t i = 0; i < forces.size(); ++i) {
    const auto r = direct.step(path.position(static_cast<double>(i + 1) * direct.period()));
    ASSERT_EQ(r.force, forces[i]) << "step " << i;
  }
}

}  // namespace
}  // namespace hvss::session
