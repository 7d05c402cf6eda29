#pragma once
// One tool's loads of one server step with the positions they were set at, so that the contact's
// reaction can be read at the state the tissue sub-steps reached (DeformationMethod::
// contact_reaction). A node's load there is f - K (x - x0) (MassPointModel::set_external_force),
// so the reaction on the tool is -sum_i (f_i - K_i (x_i - x0_i)).

#include <Eigen/Core>

#include <cstddef>
#include <span>
#include <vector>

namespace hvss::deformation {

class LoadRecord {
 public:
  void clear() { entries_.clear(); }
  void add(int node, const Eigen::Vector3d& force, const Eigen::Matrix3d& stiffness,
           const Eigen::Vector3d& position) {
    entries_.push_back({node, force, stiffness, position});
  }
  Eigen::Vector3d reaction(std::span<const Eigen::Vector3d> positions) const {
    Eigen::Vector3d r = Eigen::Vector3d::Zero();
    for (const Entry& e : entries_) {
      r -= e.force - e.stiffness * (positions[static_cast<std::size_t>(e.node)] - e.position);
    }
    return r;
  }

 private:
  struct Entry {
    int node;
    Eigen::Vector3d force;
    Eigen::Matrix3d stiffness;
    Eigen::Vector3d position;  // x0: where the node was when the load was set
  };
  std::vector<Entry> entries_;
};

}  // namespace hvss::deformation
