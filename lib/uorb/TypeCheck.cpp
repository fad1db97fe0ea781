#include "uorb/TypeCheck.hpp"

#include <cstdio>

namespace uORB {

namespace {
std::atomic<MisuseReporter> g_reporter{nullptr};
}  // namespace

void set_misuse_reporter(MisuseReporter reporter) { g_reporter.store(reporter, std::memory_order_release); }

void report_misuse(const char *text) {
  if (MisuseReporter r = g_reporter.load(std::memory_order_acquire)) {
    r(text);
  } else {
    std::fprintf(stderr, "ERROR  %s\n", text);
  }
}

void report_size_mismatch(const orb_metadata *meta, size_t type_size, const char *accessor) {
  char text[160];
  if (meta == nullptr) {
    std::snprintf(text, sizeof(text), "uORB %s: no topic (null metadata): refused", accessor);
  } else {
    std::snprintf(text, sizeof(text), "uORB %s: a %zu-byte struct for topic %s of %u bytes: refused", accessor,
                  type_size, meta->o_name, static_cast<unsigned>(meta->o_size));
  }
  report_misuse(text);
}

}  // namespace uORB
