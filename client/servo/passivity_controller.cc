#include "client/servo/passivity_controller.h"
