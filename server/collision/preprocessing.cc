#include "server/collision/preprocessing.h"

#include "server/collision/backtracking.h"

namespace hvss::collision {

PreprocessingResult preprocess(const CollisionWorld& world, const Eigen::Vector3d& previous,
                               const Eigen::Vector3d& current,
                               const PreprocessingSettings& settings) {
  PreprocessingResult out;
  const double r = settings.tool_radius;
  const auto is_inside = [&](const Eigen::Vector3d& p) { return world.sphere_penetrates(p, r); };
  out.contacts = world.sphere_contacts(current, r);
  const bool now_inside = !out.contacts.empty() || is_inside(current);
  if (previous == current || is_inside(previous)) return out;  // no motion, or already in contact

  Eigen::Vector3d colliding = current;
  if (!now_inside) {
    // Both ends free: bisection cannot see a thin part crossed within the step; sweep for it.
    const auto toi = world.sweep(previous, current, r);
    if (!toi) return out;
    // Step a little past the time of impact so the bracket's inside end is really inside.
    const double t = std::min(1.0, *toi + 1e-3);
    colliding = previous + t * (current - previous);
    if (!is_inside(colliding)) {
      // A graze: the swept sphere touches the surface but never enters it. No tunnelling.
      out.first_contact = previous + *toi * (current - previous);
      return out;
    }
    out.tunnelled = true;
  }
  const auto found =
      backtrack(previous, colliding, is_inside, settings.step_amount, settings.epsilon);
  out.first_contact = found.position;
  out.backtrack_steps = found.steps;
  return out;
}

}  // namespace hvss::collision
