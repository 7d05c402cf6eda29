#pragma once
// Server code names the scene file's loader here; it lives below client and server.
#include "common/scene/scene_loader.h"
