#pragma once
// The `param` shell command: show, set, set-default, reset, reset_all, save, load, status.

#include "platform/shell.hpp"

namespace omnindt {
void register_param_command(platform::Shell &shell);
}
