// The parameter file loader (lib/parameters ParamStore::load, what the image runs at boot on
// <workdir>/parameters.txt and `param load` on any file). Byte 0 bit 0 set: the rest is a body
// that gets the header and a correct CRC-32 trailer, so the fuzzer reaches the line parser
// behind the CRC check (it cannot invert a CRC itself); clear: the rest is the file as is.
// Checked beyond "no crash": a refused file changes nothing, and every value the store holds
// after a load is finite and within its declared range.

#include <zlib.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "FuzzSupport.hpp"
#include "parameters/param.hpp"

namespace {

std::string with_crc(std::string_view body) {
  std::string text = "# omnindt parameters v1\n";
  text += body;
  if (!text.empty() && text.back() != '\n') text += '\n';
  const uLong crc = crc32(0L, reinterpret_cast<const Bytef *>(text.data()), static_cast<uInt>(text.size()));
  char trailer[32];
  std::snprintf(trailer, sizeof(trailer), "# crc32 %08lx\n", crc);
  return text + trailer;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  omnindt::fuzz::ByteReader in(data, size);
  const bool fix_crc = (in.byte() & 1) != 0;
  const std::string path = omnindt::fuzz::scratch_dir() + "/parameters.txt";
  omnindt::fuzz::write_file(path, fix_crc ? with_crc(in.rest()) : std::string(in.rest()));

  omnindt::ParamStore &store = omnindt::ParamStore::instance();
  store.reset_for_tests();
  std::vector<std::string> warnings;
  const omnindt::Status load = store.load(path, &warnings);
  const bool loaded = load.ok();
  for (int i = 0; i < static_cast<int>(omnindt::kParamCount); ++i) {
    const double v = store.get(i);
    const omnindt::ParamInfo &p = store.info(i);
    if (!loaded && store.is_changed(i)) __builtin_trap();
    // Floats are stored as float: compare with the bounds rounded the same way.
    const bool is_float = p.type == omnindt::ParamType::Float;
    const double lo = is_float ? static_cast<double>(static_cast<float>(p.min)) : p.min;
    const double hi = is_float ? static_cast<double>(static_cast<float>(p.max)) : p.max;
    if (!std::isfinite(v) || v < lo || v > hi) __builtin_trap();
  }
  if (!loaded && load.error().empty()) __builtin_trap();
  return 0;
}
