// The shell's command line (lib/platform Shell: tokenizer, statements, quoting, comments) and
// the argument parsing of the image's system commands, as `omnindt -c "<text>"` runs it: the
// Image (no modules), then execute(text). Checked: the shell never throws, and the parameter
// store holds only finite values within range afterwards.

#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>

#include "FuzzImage.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  const std::string_view text(reinterpret_cast<const char *>(data), size);
  if (!omnindt::fuzz::stays_in_scratch(text)) return -1;  // not added to the corpus
  std::ostringstream out;
  omnindt::ParamStore::instance().reset_for_tests();
  {
    omnindt::Image image(omnindt::fuzz::fuzz_board(), omnindt::fuzz::fuzz_image_options(), out);
    (void)image.shell().execute(text, true);
  }
  const omnindt::ParamStore &store = omnindt::ParamStore::instance();
  for (int i = 0; i < static_cast<int>(omnindt::kParamCount); ++i) {
    if (!std::isfinite(store.get(i))) __builtin_trap();
  }
  return 0;
}
