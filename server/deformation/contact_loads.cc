#include "server/deformation/contact_loads.h"

#include <stdexcept>

namespace hvss::deformation {

ContactLoads::ContactLoads(int node_count)
    : force_(static_cast<std::size_t>(node_count), Eigen::Vector3d::Zero()),
      stiffness_(static_cast<std::size_t>(node_count), Eigen::Matrix3d::Zero()),
      seen_(static_cast<std::size_t>(node_count), 0) {}

void ContactLoads::add(int node, const Eigen::Vector3d& force, const Eigen::Matrix3d& stiffness) {
  if (node < 0 || node >= static_cast<int>(force_.size())) {
    throw std::out_of_range("ContactLoads::add: node out of range");
  }
  const auto i = static_cast<std::size_t>(node);
  if (!seen_[i]) {
    seen_[i] = 1;
    touched_.push_back(node);
  }
  force_[i] += force;
  stiffness_[i] += stiffness;
}

void ContactLoads::commit(tissue::MassPointModel& model) {
  if (model.node_count() != static_cast<int>(force_.size())) {
    throw std::invalid_argument("ContactLoads::commit: model has a different node count");
  }
  for (int node : previous_) {
    if (!seen_[static_cast<std::size_t>(node)])
      model.set_external_force(node, Eigen::Vector3d::Zero());
  }
  previous_.clear();
  for (int node : touched_) {
    const auto i = static_cast<std::size_t>(node);
    model.set_external_force(node, force_[i], stiffness_[i]);
    force_[i].setZero();
    stiffness_[i].setZero();
    seen_[i] = 0;
    previous_.push_back(node);
  }
  touched_.clear();
}

}  // namespace hvss::deformation
