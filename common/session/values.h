#pragma once
// The plain values a session exchanges, client and server alike, with no DDS and no protobuf:
// the client's servo loop publishes ToolCommands and renders Feedback; the server's session core
// (server/session/session.h) takes each seat's newest SeatCommand and gives a Feedback per seat.
// common/transport/wire_values.h converts each to and from its hvss.v1 wire message, once for
// every program (and the latency bench, which skips DDS but not the conversions).
//
// ToolCommand, Feedback and ContactModel are trivially copyable (std::array, not Eigen): they
// cross threads in concurrency::TripleBuffer and SpscRing.

#include <Eigen/Core>

#include <array>
#include <cstdint>

namespace hvss::session {

// The local contact model the server sends with each Feedback (proto hvss.v1.LocalContactModel):
//   f(x) = f_ref + K (x - x_ref)
// evaluated by the client at its current device position (client/render/local_contact_model.h).
struct ContactModel {
  bool valid = false;                          // false: no contact (the client fades to no force)
  std::array<double, 3> contact_point{};       // p, m, on the tissue surface (informative)
  std::array<double, 3> normal{};              // n, unit, out of the tissue
  std::array<double, 9> stiffness{};           // K, row-major, N/m
  std::array<double, 3> reference_position{};  // x_ref, m
  std::array<double, 3> reference_force{};     // f_ref, N

  Eigen::Vector3d p() const noexcept {
    return {contact_point[0], contact_point[1], contact_point[2]};
  }
  Eigen::Vector3d n() const noexcept { return {normal[0], normal[1], normal[2]}; }
  Eigen::Vector3d x_ref() const noexcept {
    return {reference_position[0], reference_position[1], reference_position[2]};
  }
  Eigen::Vector3d f_ref() const noexcept {
    return {reference_force[0], reference_force[1], reference_force[2]};
  }
  Eigen::Matrix3d K() const noexcept {  // row-major array -> matrix
    Eigen::Matrix3d k;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) k(r, c) = stiffness[static_cast<std::size_t>(3 * r + c)];
    return k;
  }
};

// One per servo tick, client -> server.
struct ToolCommand {
  std::uint64_t seq = 0;             // 1, 2, ... per tick
  std::int64_t device_time_ns = 0;   // servo clock when the device was read
  std::array<double, 3> position{};  // m
  std::array<double, 3> velocity{};  // m/s
  std::uint32_t buttons = 0;
  // The forces of the previous tick (trace columns response, mapped, device) and the Eq. 2
  // variance of the device force up to it: what observers show of the client (wire.proto).
  std::uint64_t forces_seq = 0;                          // the tick they belong to; 0: none yet
  std::array<double, 3> response{}, mapped{}, device{};  // N
  std::array<double, 3> device_variance{};               // N^2 per axis
};

// A seat's newest command as the server received it.
struct SeatCommand {
  Eigen::Vector3d position{0, 0, 0};  // tool centre, m
  std::uint64_t seq = 0;
  std::int64_t device_time_ns = 0;
  std::int64_t receive_ns = 0;  // server clock when it arrived
  std::uint64_t client_id = 0;  // ToolCommand.client_id: who drives the seat
};

// One per server step per present seat, server -> client. seq 0 means "nothing received yet".
struct Feedback {
  std::uint64_t seq = 0;                    // the server step (the envelope's sequence number)
  std::uint64_t command_seq = 0;            // latest ToolCommand the server used
  std::int64_t command_device_time_ns = 0;  // its device_time_ns, echoed (round trip)
  std::uint64_t driver_client_id = 0;       // client_id of that command
  std::int64_t server_time_ns = 0;          // server clock at the end of its step
  std::int64_t receive_time_ns = 0;         // client clock when it was received
  std::array<double, 3> force{};            // response force, N, before map and smooth
  ContactModel model;
};

}  // namespace hvss::session
