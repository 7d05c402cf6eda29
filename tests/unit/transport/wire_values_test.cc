// common/transport/wire_values.h: every field of the session's plain values survives the trip to
// its wire message and back, and a model without its nine stiffness entries is not valid.
#include "common/transport/wire_values.h"

#include <gtest/gtest.h>

namespace hvss::transport {
namespace {

session::ContactModel a_model() {
  session::ContactModel m;
  m.valid = true;
  m.contact_point = {1, 2, 3};
  m.normal = {0, 0, 1};
  for (std::size_t i = 0; i < 9; ++i) m.stiffness[i] = -100.0 * static_cast<double>(i + 1);
  m.reference_position = {0.025, 0.005, 0.032};
  m.reference_force = {0.1, -0.2, 0.6};
  return m;
}

void expect_equal(const session::ContactModel& a, const session::ContactModel& b) {
  EXPECT_EQ(a.valid, b.valid);
  EXPECT_EQ(a.contact_point, b.contact_point);
  EXPECT_EQ(a.normal, b.normal);
  EXPECT_EQ(a.stiffness, b.stiffness);
  EXPECT_EQ(a.reference_position, b.reference_position);
  EXPECT_EQ(a.reference_force, b.reference_force);
}

TEST(WireValues, ToolCommandReachesTheServerAsASeatCommand) {
  session::ToolCommand c{.seq = 42,
                         .device_time_ns = 123'456'789,
                         .position = {0.01, 0.02, 0.03},
                         .velocity = {0.1, 0.2, 0.3},
                         .buttons = 3,
                         .forces_seq = 41,
                         .response = {0.5, 0, 0},
                         .mapped = {0, 0.25, 0},
                         .device = {0, 0, 0.125},
                         .device_variance = {1e-6, 2e-6, 3e-6}};
  v1::ToolCommand w;
  w.set_client_id(77);
  to_wire(c, w);
  EXPECT_EQ(w.velocity().y(), 0.2);
  EXPECT_EQ(w.buttons(), 3u);
  EXPECT_EQ(w.forces_seq(), 41u);  // what observers and hvss-view show of the client
  EXPECT_EQ(w.response_force().x(), 0.5);
  EXPECT_EQ(w.mapped_force().y(), 0.25);
  EXPECT_EQ(w.device_force().z(), 0.125);
  EXPECT_EQ(w.device_force_variance().z(), 3e-6);
  const session::SeatCommand s = seat_command(w, 999);
  EXPECT_EQ(s.seq, 42u);
  EXPECT_EQ(s.device_time_ns, 123'456'789);
  EXPECT_EQ(s.position, Eigen::Vector3d(0.01, 0.02, 0.03));
  EXPECT_EQ(s.receive_ns, 999);
  EXPECT_EQ(s.client_id, 77u);
}

TEST(WireValues, FeedbackRoundTripsEveryField) {
  session::Feedback f;
  f.seq = 17;
  f.command_seq = 1500;
  f.command_device_time_ns = 1'500'000'000;
  f.driver_client_id = 5;
  f.server_time_ns = 2'000'000'000;
  f.force = {0.1, -0.2, 0.6};
  f.model = a_model();
  v1::Feedback w;
  w.set_seat(2);
  to_wire(f, w);
  EXPECT_EQ(w.server_step(), 17u);
  EXPECT_EQ(w.seat(), 2u);
  EXPECT_EQ(w.model().stiffness_size(), 9);
  to_wire(f, w);  // reused: still nine entries
  EXPECT_EQ(w.model().stiffness_size(), 9);
  const session::Feedback back = feedback(w, 17, 3'000'000'000);
  EXPECT_EQ(back.seq, 17u);
  EXPECT_EQ(back.command_seq, f.command_seq);
  EXPECT_EQ(back.command_device_time_ns, f.command_device_time_ns);
  EXPECT_EQ(back.driver_client_id, f.driver_client_id);
  EXPECT_EQ(back.server_time_ns, f.server_time_ns);
  EXPECT_EQ(back.receive_time_ns, 3'000'000'000);
  EXPECT_EQ(back.force, f.force);
  expect_equal(back.model, f.model);
}

TEST(WireValues, AModelWithoutNineStiffnessEntriesIsNotValid) {
  v1::LocalContactModel w;
  to_wire(a_model(), w);
  w.mutable_stiffness()->Truncate(4);
  EXPECT_FALSE(contact_model(w).valid);
}

}  // namespace
}  // namespace hvss::transport
