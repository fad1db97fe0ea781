#pragma once
// Where the SITL gauge's pseudo-terminal link lives when neither `gauge_sim start -l` nor
// `echometer start -d` names one: <workdir>/gauge_pty, the workdir being the folder of the
// image's parameter file (omnindt -d). With a bare parameter file name (tests), a per-process path
// under /tmp, so that no test writes into the source tree and parallel tests never share a link.

#include <unistd.h>

#include <filesystem>
#include <string>

namespace omnindt::echometer {

inline std::string defaultSitlDevice(const std::string &parameter_file) {
  const std::filesystem::path dir = std::filesystem::path(parameter_file).parent_path();
  if (dir.empty()) return "/tmp/omnindt-" + std::to_string(getpid()) + "-gauge_pty";
  return (dir / "gauge_pty").string();
}

}  // namespace omnindt::echometer
