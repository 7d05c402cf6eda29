#include "server/session/session.h"

#include <stdexcept>

namespace hvss::session {
namespace {

ContactStiffnessSettings stiffness_settings(const v1::Scene& scene, const SessionOptions& o) {
  ContactStiffnessSettings s = o.stiffness;
  if (s.prior_n_per_m < 0) s.prior_n_per_m = scene.methods().penalty_stiffness_n_per_m();
  return s;
}

std::array<double, 3> arr(const Eigen::Vector3d& x) { return {x.x(), x.y(), x.z()}; }

}  // namespace

Session::Session(loop::Simulation& sim, const v1::Scene& scene, const SessionOptions& options)
    : sim_(sim),
      seat_table_(sim.tool_count(), options.lease_ns),
      stiffness_(static_cast<std::size_t>(sim.tool_count()),
                 ContactStiffnessEstimator(stiffness_settings(scene, options))),
      targets_(static_cast<std::size_t>(sim.tool_count())),
      results_(static_cast<std::size_t>(sim.tool_count())),
      out_(static_cast<std::size_t>(sim.tool_count())),
      start_(sim.tissue().tool.start),
      radius_(sim.tissue().tool.radius) {}

std::span<const SeatStep> Session::step(std::span<const SeatCommand* const> newest,
                                        std::int64_t now_ns) {
  if (newest.size() != out_.size())
    throw std::invalid_argument("Session::step: one command slot per seat");
  for (std::size_t i = 0; i < out_.size(); ++i) {
    const int seat = static_cast<int>(i);
    out_[i].event = seat_table_.update(seat, newest[i], now_ns);
    const SeatState& s = seat_table_.seat(seat);
    out_[i].present = s.present;
    targets_[i] = {s.present ? s.command.position : start_, s.present};
    // A new contact after the seat was away starts from the prior.
    if (out_[i].event == SeatEvent::kLeft) stiffness_[i].reset();
  }
  sim_.step(targets_, results_);
  ++steps_;
  for (std::size_t i = 0; i < out_.size(); ++i) {
    SeatStep& o = out_[i];
    o.result = results_[i];
    o.normal_stiffness = 0;
    if (!o.present) continue;
    const SeatCommand& command = seat_table_.seat(static_cast<int>(i)).command;
    const Eigen::Matrix3d& k = stiffness_[i].update(o.result);
    Feedback& f = o.feedback;
    f.seq = steps_;
    f.command_seq = command.seq;
    f.command_device_time_ns = command.device_time_ns;
    f.driver_client_id = command.client_id;
    f.server_time_ns = now_ns;
    f.force = arr(o.result.force);
    f.model = contact_model(o.result, k, radius_);
    if (f.model.valid) {
      const Eigen::Vector3d n = o.result.force.normalized();
      o.normal_stiffness = n.dot(k * n);
    }
  }
  return out_;
}

}  // namespace hvss::session
