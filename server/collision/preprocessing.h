#pragma once
// The preprocessing step (paper, Sec. II-A): detect the tool's contacts with FCL and, when the
// last motion went from free to colliding, backtrack along it (Algorithm I) to the first-contact
// position. A motion that tunnels through a thin part within one step (start and end both free)
// is caught by the continuous check and treated as colliding at the swept time of impact.

#include "server/collision/collision_world.h"

#include <Eigen/Core>

#include <optional>
#include <vector>

namespace hvss::collision {

struct PreprocessingSettings {
  double tool_radius = 0;
  int step_amount = 10;   // Algorithm I's stepAmount
  double epsilon = 1e-4;  // Algorithm I's epsilon
};

struct PreprocessingResult {
  std::vector<Contact> contacts;                 // at the tool's current position
  std::optional<Eigen::Vector3d> first_contact;  // when this motion entered contact
  bool tunnelled = false;  // the motion crossed tissue that both end points miss
  int backtrack_steps = 0;
};

PreprocessingResult preprocess(const CollisionWorld& world, const Eigen::Vector3d& previous,
                               const Eigen::Vector3d& current,
                               const PreprocessingSettings& settings);

}  // namespace hvss::collision
