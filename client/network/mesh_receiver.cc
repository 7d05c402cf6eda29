#include "client/network/mesh_receiver.h"
