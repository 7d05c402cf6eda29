#include "client/servo/feedback_watchdog.h"
