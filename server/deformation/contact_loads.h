#pragma once
// The contact loads of one server step, summed over every tool (one per seat, docs/MULTISEAT.md).
//
// Each tool's deformation method adds its node loads here instead of setting them on the model;
// the server step then sets the sums once (commit). Two tools that touch the same node thus add
// their forces and their stiffnesses K = -df/dx (both PSD, so the sum stays PSD and the implicit
// step stays stable), and a load no tool renews is removed. Setting an unchanged load does not
// wake a sleeping model (MassPointModel::set_external_force), so committing the same loads step
// after step keeps a resting model asleep.

#include "server/tissue/mass_point_model.h"

#include <Eigen/Core>

#include <vector>

namespace hvss::deformation {

class ContactLoads {
 public:
  explicit ContactLoads(int node_count);

  // Adds a load on `node` with its stiffness -df/dx (symmetric PSD, N/m) for the coming step.
  void add(int node, const Eigen::Vector3d& force, const Eigen::Matrix3d& stiffness);
  void add(int node, const Eigen::Vector3d& force) { add(node, force, Eigen::Matrix3d::Zero()); }

  // Sets the sums on the model (zero on the nodes loaded at the last commit and not now) and
  // starts the next step's sums empty.
  void commit(tissue::MassPointModel& model);

  // This step's sum on a node so far (tests, diagnostics).
  Eigen::Vector3d force(int node) const { return force_.at(node); }
  int loaded_nodes() const { return static_cast<int>(touched_.size()); }

 private:
  std::vector<Eigen::Vector3d> force_;
  std::vector<Eigen::Matrix3d> stiffness_;
  std::vector<char> seen_;
  std::vector<int> touched_;   // nodes with a load this step, in first-added order
  std::vector<int> previous_;  // nodes set at the last commit
};

}  // namespace hvss::deformation
