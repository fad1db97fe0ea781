#pragma once
// Where the image's read-only files live (init scripts, airframes, scenarios, URDF): the ROMFS
// root, set once at boot by the image (`omnindt -r <dir>`); the default is the source tree's
// ROMFS so that a build runs from anywhere. Modules resolve their files through it, never
// through the current directory.

#include <string>
#include <string_view>

namespace platform {

void set_romfs_root(std::string root);
const std::string &romfs_root();

// `relative` under the ROMFS root; an absolute path is returned unchanged.
std::string romfs_path(std::string_view relative);

}  // namespace platform
