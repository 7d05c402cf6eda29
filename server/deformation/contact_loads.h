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

#include <span>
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

// One tool's loads of one step, kept by its deformation method so that the contact's reaction
// can be read at the state the sub-steps reached: the load a node feels there is
// f - K (x - x0) (MassPointModel::set_external_force), so the reaction on the tool is
// -sum_i (f_i - K_i (x_i - x0_i)).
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
