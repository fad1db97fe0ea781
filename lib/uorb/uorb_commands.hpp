#pragma once
// Shell commands of the bus: `listener` and `uorb top|status`.

#include "platform/shell.hpp"

namespace uORB {
void register_commands(platform::Shell &shell);
}
