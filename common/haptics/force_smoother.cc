#include "common/haptics/force_smoother.h"

#include <stdexcept>

namespace hvss::haptics {

ForceSmoother::ForceSmoother(int step_amount, const Eigen::Vector3d& initial)
    : step_amount_(step_amount),
      step_(step_amount),
      output_(initial.allFinite() ? initial : Eigen::Vector3d::Zero()),
      target_(output_),
      step_force_(Eigen::Vector3d::Zero()) {
  if (step_amount < 1) throw std::invalid_argument("ForceSmoother: step_amount must be >= 1");
}

bool ForceSmoother::submit(const Eigen::Vector3d& response) noexcept {
  if (!response.allFinite() || response == target_) return false;
  // Restart from where the device IS (output_), not from the old target: restarting from the
  // target would make the output jump by the unfinished part of the previous ramp.
  target_ = response;
  step_ = 0;
  step_force_ = (target_ - output_) / step_amount_;
  return true;
}

const Eigen::Vector3d& ForceSmoother::tick() noexcept {
  // The intended Algorithm II: the body of the printed while loop, executed once per tick.
  if (step_ < step_amount_) {
    ++step_;
    // Land exactly on the target at the last step; stepAmount additions would drift by rounding.
    output_ = step_ == step_amount_ ? target_ : Eigen::Vector3d(output_ + step_force_);
  }
  return output_;
}

void ForceSmoother::reset(const Eigen::Vector3d& force) noexcept {
  output_ = force.allFinite() ? force : Eigen::Vector3d::Zero();
  target_ = output_;
  step_force_.setZero();
  step_ = step_amount_;
}

Eigen::Vector3d printed_algorithm_ii(PrintedAlgorithmIIState& state,
                                     const Eigen::Vector3d& force_from_cr,
                                     int step_amount) noexcept {
  // Fig. 4 line by line (the defect is the while loop: it completes the ramp in this one call).
  if (state.response_force != force_from_cr) {
    state.response_force = force_from_cr;
    state.step = 0;
    state.step_force = (state.response_force - state.feedback_force) / step_amount;
  }
  while (state.step < step_amount) {
    state.feedback_force += state.step_force;
    ++state.step;
  }
  return state.feedback_force;  // setPhantomForce(feedbackForce)
}

}  // namespace hvss::haptics
