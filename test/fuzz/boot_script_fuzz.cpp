// Airframe and rcS files as the image boots them (lib/image Image::boot: ROMFS/init.d/rcS run by
// the image's script reader, whose `airframe load` runs ROMFS/init.d/airframes/<id>_<name>).
// Input: the rcS text, a NUL byte, the airframe text (4100, the board's default; without a NUL
// the stock `airframe load` is the rcS). Each input boots a fresh Image (no modules) from a
// scratch ROMFS and working directory. Checked: boot returns (0, 1 or 2) and the parameter
// store holds only finite values afterwards.

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <sstream>
#include <string>

#include "FuzzImage.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  const std::string_view input(reinterpret_cast<const char *>(data), size);
  const size_t nul = input.find('\0');
  const std::string_view rcs = nul == std::string_view::npos ? std::string_view("airframe load\n") : input.substr(0, nul);
  const std::string_view airframe = nul == std::string_view::npos ? input : input.substr(nul + 1);
  if (!omnindt::fuzz::stays_in_scratch(rcs) || !omnindt::fuzz::stays_in_scratch(airframe)) return -1;
  const std::string &romfs = omnindt::fuzz::fuzz_romfs();
  omnindt::fuzz::write_file(romfs + "/init.d/rcS", rcs);
  omnindt::fuzz::write_file(romfs + "/init.d/airframes/4100_fuzz", airframe);
  const omnindt::ImageOptions options = omnindt::fuzz::fuzz_image_options();
  std::error_code ec;
  std::filesystem::remove(options.workdir + "/parameters.txt", ec);  // each boot starts alike

  std::ostringstream out;
  omnindt::ParamStore::instance().reset_for_tests();
  {
    omnindt::Image image(omnindt::fuzz::fuzz_board(), options, out);
    const int rc = image.boot();
    if (rc < 0 || rc > 2) __builtin_trap();
  }
  const omnindt::ParamStore &store = omnindt::ParamStore::instance();
  for (int i = 0; i < static_cast<int>(omnindt::kParamCount); ++i) {
    if (!std::isfinite(store.get(i))) __builtin_trap();
  }
  return 0;
}
