#pragma once
// Algorithm I of the paper (Fig. 2, "Backtracking method in preprocessing step"). FCL-free.

#include <Eigen/Core>

#include <functional>

namespace hvss::collision {

struct BacktrackResult {
  Eigen::Vector3d position;  // last position known to be OUTSIDE (is_inside false)
  int steps = 0;             // Algorithm I iterations run (the paper's `step` - 1)
  bool converged = false;  // bracket around the first contact <= epsilon * |last_free - colliding|
};

// The tool moved from `last_free` (outside) to `colliding` (is_inside true). Algorithm I, as
// printed:
//   step <- 1; timeFactor <- 1
//   while step < stepAmount and timeFactor > epsilon:
//     inside <- IsInside(currentPos) ? 1 : -1
//     timeFactor <- 1 / 2^step
//     currentPos += inside * timeFactor * moveDir
//     step <- step + 1
// with currentPos starting at `colliding` and moveDir = last_free - colliding, i.e. pointing back
// along the motion: inside -> move back, outside -> move forward. It is a bisection towards the
// first-contact position, and epsilon is relative to |moveDir| exactly as timeFactor is.
//
// The paper returns currentPos, which was moved after the last test and never tested itself, so it
// can be inside the tissue. Here the iteration is run unchanged and the bracket it implies is kept:
// the untested final currentPos is tested once more (that halves the bracket too), and the result
// is the tested position closest to the contact on the outside. So after n iterations the
// position error is <= |moveDir| / 2^n, and the tool never ends inside.
//
// Edge cases:
//  - step_amount <= 1: no iteration; only the final test at `colliding` runs.
//  - `colliding` tests outside (precondition broken, e.g. the tool passed right through a thin
//    part): nothing to backtrack, returns `colliding` with steps = 1 (0 when step_amount <= 1),
//    converged = true. A thin part
//    between the two positions is invisible to any bisection; use CollisionWorld::sweep().
//  - every tested point is inside: then the answer rests on `last_free`, which is tested; if it is
//    inside too, `last_free` is returned with converged = false (nothing outside is known).
//  - last_free == colliding: same as the previous case (bracket of length 0).
BacktrackResult backtrack(const Eigen::Vector3d& last_free, const Eigen::Vector3d& colliding,
                          const std::function<bool(const Eigen::Vector3d&)>& is_inside,
                          int step_amount, double epsilon);

}  // namespace hvss::collision
