#pragma once
// The state of all mass points of a model and the loads on them, shared by the integrators.

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace hvss::tissue {

struct NodeState {
  std::vector<Eigen::Vector3d> position;  // [m]
  std::vector<Eigen::Vector3d> velocity;  // [m/s]
  std::vector<double> mass;               // lumped [kg]
  std::vector<std::uint8_t> fixed;        // 1: boundary condition, never moves
};

struct Loads {
  std::vector<Eigen::Vector3d> external;  // per node [N]
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();
};

}  // namespace hvss::tissue
