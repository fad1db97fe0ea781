#include "platform/romfs.hpp"

#include <filesystem>

#ifndef OMNINDT_DEFAULT_ROMFS
#define OMNINDT_DEFAULT_ROMFS "ROMFS"
#endif

namespace platform {
namespace {
std::string &root() {
  static std::string r{OMNINDT_DEFAULT_ROMFS};
  return r;
}
}  // namespace

void set_romfs_root(std::string r) { root() = std::move(r); }

const std::string &romfs_root() { return root(); }

std::string romfs_path(std::string_view relative) {
  const std::filesystem::path p(relative);
  if (p.is_absolute()) return p.string();
  return (std::filesystem::path(root()) / p).string();
}

}  // namespace platform
