#pragma once
// Server code names the scene's meshes here; they live below client and server.
#include "common/scene/scene_meshes.h"
