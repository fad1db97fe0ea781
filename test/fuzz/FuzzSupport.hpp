#pragma once
// What the fuzz targets share: a scratch directory of the process for the inputs a library reads
// from a file, and a byte reader that turns the head of an input into choices.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <string_view>

namespace omnindt::fuzz {

// A private directory under $TMPDIR (or /tmp), made once per process; `make fuzz` runs each
// target with its working directory inside build-fuzz, so relative paths land there too.
inline const std::string &scratch_dir() {
  static const std::string dir = [] {
    const char *base = std::getenv("TMPDIR");
    std::string pattern = std::string(base != nullptr && *base != '\0' ? base : "/tmp") + "/omnindt-fuzz-XXXXXX";
    if (::mkdtemp(pattern.data()) == nullptr) std::abort();
    return pattern;
  }();
  return dir;
}

inline void write_file(const std::string &path, std::string_view text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  if (!out) std::abort();
}

// Takes bytes from the front of an input; past the end it yields zeros.
class ByteReader {
 public:
  ByteReader(const uint8_t *data, size_t size) : data_(data), size_(size) {}
  uint8_t byte() { return pos_ < size_ ? data_[pos_++] : 0; }
  template <class T>
  T take() {
    T v{};
    const size_t n = pos_ + sizeof(T) <= size_ ? sizeof(T) : size_ - pos_;
    std::memcpy(&v, data_ + pos_, n);
    pos_ += n;
    return v;
  }
  std::string_view rest() const {
    return {reinterpret_cast<const char *>(data_ + pos_), size_ - pos_};
  }
  size_t remaining() const { return size_ - pos_; }

 private:
  const uint8_t *data_;
  size_t size_;
  size_t pos_{0};
};

}  // namespace omnindt::fuzz
