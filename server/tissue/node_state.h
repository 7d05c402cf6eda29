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

// The stiffness of a position-dependent external load on one node (a contact): the load acting
// at position x is  external[node] - stiffness (x - reference),  its first-order model about the
// position `reference` where it was evaluated. The implicit integrator puts `stiffness` into its
// system matrix (Baraff & Witkin 1998 treat every position-dependent force so), which keeps stiff
// penalty and spring contacts from chattering at the server rate; Verlet evaluates it explicitly.
struct ExternalStiffness {
  int node = 0;
  Eigen::Matrix3d stiffness = Eigen::Matrix3d::Zero();  // -df/dx, symmetric PSD [N/m]
  Eigen::Vector3d reference = Eigen::Vector3d::Zero();  // [m]
};

struct Loads {
  std::vector<Eigen::Vector3d> external;     // per node, at the reference position [N]
  std::vector<ExternalStiffness> stiffness;  // at most one entry per node
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();
};

// out[i] = the external load on node i at `position` (the stiffness terms included).
inline void external_loads_at(const Loads& loads, const std::vector<Eigen::Vector3d>& position,
                              std::vector<Eigen::Vector3d>& out) {
  out = loads.external;
  for (const ExternalStiffness& e : loads.stiffness) {
    const auto i = static_cast<std::size_t>(e.node);
    out[i] -= e.stiffness * (position[i] - e.reference);
  }
}

}  // namespace hvss::tissue
