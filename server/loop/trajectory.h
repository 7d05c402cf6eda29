#pragma once
// The scripted tool paths (common/scene/trajectory.h) under the names the server's loop code
// uses.
#include "common/scene/trajectory.h"

namespace hvss::loop {

using scene::closed_loop;
using scene::kStrokeLength;
using scene::load_trajectory;
using scene::press_tumour;
using scene::repeat_position;
using scene::Trajectory;
using scene::Waypoint;

}  // namespace hvss::loop
