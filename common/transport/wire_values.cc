#include "common/transport/wire_values.h"

namespace hvss::transport {
namespace {

void set(v1::Vec3& v, const std::array<double, 3>& x) {
  v.set_x(x[0]);
  v.set_y(x[1]);
  v.set_z(x[2]);
}

std::array<double, 3> get(const v1::Vec3& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

void to_wire(const session::ToolCommand& c, v1::ToolCommand& out) {
  out.set_seq(c.seq);
  out.set_device_time_ns(c.device_time_ns);
  set(*out.mutable_position(), c.position);
  set(*out.mutable_velocity(), c.velocity);
  out.set_buttons(c.buttons);
  out.set_forces_seq(c.forces_seq);
  set(*out.mutable_response_force(), c.response);
  set(*out.mutable_mapped_force(), c.mapped);
  set(*out.mutable_device_force(), c.device);
  set(*out.mutable_device_force_variance(), c.device_variance);
}

session::SeatCommand seat_command(const v1::ToolCommand& m, std::int64_t receive_ns) {
  session::SeatCommand c;
  const auto& p = m.position();
  c.position = {p.x(), p.y(), p.z()};
  c.seq = m.seq();
  c.device_time_ns = m.device_time_ns();
  c.receive_ns = receive_ns;
  c.client_id = m.client_id();
  return c;
}

void to_wire(const session::ContactModel& m, v1::LocalContactModel& out) {
  out.set_valid(m.valid);
  set(*out.mutable_contact_point(), m.contact_point);
  set(*out.mutable_normal(), m.normal);
  out.mutable_stiffness()->Resize(9, 0.0);
  for (int i = 0; i < 9; ++i) out.set_stiffness(i, m.stiffness[static_cast<std::size_t>(i)]);
  set(*out.mutable_reference_position(), m.reference_position);
  set(*out.mutable_reference_force(), m.reference_force);
}

session::ContactModel contact_model(const v1::LocalContactModel& w) {
  session::ContactModel m;
  m.valid = w.valid() && w.stiffness_size() == 9;
  m.contact_point = get(w.contact_point());
  m.normal = get(w.normal());
  for (int i = 0; i < 9 && i < w.stiffness_size(); ++i)
    m.stiffness[static_cast<std::size_t>(i)] = w.stiffness(i);
  m.reference_position = get(w.reference_position());
  m.reference_force = get(w.reference_force());
  return m;
}

void to_wire(const session::Feedback& f, v1::Feedback& out) {
  out.set_command_seq(f.command_seq);
  out.set_command_device_time_ns(f.command_device_time_ns);
  out.set_driver_client_id(f.driver_client_id);
  out.set_server_step(f.seq);
  out.set_server_time_ns(f.server_time_ns);
  set(*out.mutable_force(), f.force);
  to_wire(f.model, *out.mutable_model());
}

session::Feedback feedback(const v1::Feedback& m, std::uint64_t seq, std::int64_t receive_ns) {
  session::Feedback f;
  f.seq = seq;
  f.command_seq = m.command_seq();
  f.command_device_time_ns = m.command_device_time_ns();
  f.driver_client_id = m.driver_client_id();
  f.server_time_ns = m.server_time_ns();
  f.receive_time_ns = receive_ns;
  f.force = get(m.force());
  f.model = contact_model(m.model());
  return f;
}

}  // namespace hvss::transport
