#include "dds/CdrCodec.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <string_view>

static_assert(std::endian::native == std::endian::little, "the codec copies little-endian CDR as is");

namespace omnindt::dds {

const char *kind_name(FieldKind k) {
  switch (k) {
    case FieldKind::Bool: return "bool";
    case FieldKind::Char: return "char";
    case FieldKind::Byte: return "byte";
    case FieldKind::Int8: return "int8";
    case FieldKind::UInt8: return "uint8";
    case FieldKind::Int16: return "int16";
    case FieldKind::UInt16: return "uint16";
    case FieldKind::Int32: return "int32";
    case FieldKind::UInt32: return "uint32";
    case FieldKind::Int64: return "int64";
    case FieldKind::UInt64: return "uint64";
    case FieldKind::Float32: return "float32";
    case FieldKind::Float64: return "float64";
    case FieldKind::Nested: return "nested";
  }
  return "?";
}

const char *to_string(DecodeError e) {
  switch (e) {
    case DecodeError::None: return "ok";
    case DecodeError::Short: return "sample shorter than its type";
    case DecodeError::Encapsulation: return "not plain CDR (encapsulation header)";
    case DecodeError::Bool: return "bool other than 0/1";
  }
  return "?";
}

const MessageDesc *find_message(std::string_view name) {
  for (const MessageDesc *m : all_messages()) {
    if (name == m->ros_type || name == m->dds_type) return m;
  }
  return nullptr;
}

const MessageDesc *find_uorb_message(std::string_view uorb_message) {
  for (const MessageDesc *m : all_messages()) {
    if (m->uorb_message != nullptr && uorb_message == m->uorb_message) return m;
  }
  return nullptr;
}

namespace {

uint32_t align(uint32_t offset, uint32_t to) { return to <= 1 ? offset : (offset + to - 1) / to * to; }

uint32_t body_size_from(const MessageDesc &m, uint32_t offset) {
  for (const FieldDesc &f : m.field_span()) {
    const uint32_t n = f.array_len ? f.array_len : 1;
    if (f.kind == FieldKind::Nested) {
      for (uint32_t i = 0; i < n; ++i) offset = body_size_from(*f.nested, offset);
    } else {
      offset = align(offset, kind_size(f.kind)) + kind_size(f.kind) * n;
    }
  }
  return offset;
}

const FieldDesc *field_named(const MessageDesc *m, std::string_view name) {
  if (m == nullptr) return nullptr;
  for (const FieldDesc &f : m->field_span()) {
    if (name == f.name) return &f;
  }
  return nullptr;
}

template <class T>
void put(uint8_t *dst, double v) {
  const T t = static_cast<T>(v);
  std::memcpy(dst, &t, sizeof(T));
}

void write_fill(uint8_t *dst, FieldKind kind, double v) {
  switch (kind) {
    case FieldKind::Bool: put<uint8_t>(dst, v != 0.0 ? 1.0 : 0.0); break;
    case FieldKind::Char:
    case FieldKind::Byte:
    case FieldKind::UInt8: put<uint8_t>(dst, v); break;
    case FieldKind::Int8: put<int8_t>(dst, v); break;
    case FieldKind::Int16: put<int16_t>(dst, v); break;
    case FieldKind::UInt16: put<uint16_t>(dst, v); break;
    case FieldKind::Int32: put<int32_t>(dst, v); break;
    case FieldKind::UInt32: put<uint32_t>(dst, v); break;
    case FieldKind::Int64: put<int64_t>(dst, v); break;
    case FieldKind::UInt64: put<uint64_t>(dst, v); break;
    case FieldKind::Float32: put<float>(dst, v); break;
    case FieldKind::Float64: put<double>(dst, v); break;
    case FieldKind::Nested: break;
  }
}

}  // namespace

uint32_t cdr_body_size(const MessageDesc &wire) { return body_size_from(wire, 0); }

// Walks the wire type in declaration order, matching uORB fields by name, and emits one copy (or
// fill) per primitive run at its fixed CDR offset.
class CodecBuilder {
 public:
  CodecBuilder(CdrCodec &codec, const MappingOptions &options) : codec_(codec), options_(options) {}

  bool build(const MessageDesc &wire, const MessageDesc *uorb, int32_t uorb_base, const std::string &prefix,
             bool dropped_parent) {
    for (const FieldDesc &w : wire.field_span()) {
      const std::string path = prefix + w.name;
      const bool dropped = dropped_parent || is_dropped(path);
      const FieldDesc *u = dropped ? nullptr : field_named(uorb, w.name);
      const uint32_t n = w.array_len ? w.array_len : 1;
      if (u != nullptr && (u->kind != w.kind || u->array_len != w.array_len)) {
        error_ = "field '" + path + "' is " + describe(*u) + " in " + codec_.uorb_->ros_type + " but " +
                 describe(w) + " in " + codec_.wire_->ros_type + ": drop it or change one of them";
        return false;
      }
      if (u == nullptr && !dropped_parent) codec_.filled_.push_back(path);
      if (w.kind == FieldKind::Nested) {
        for (uint32_t i = 0; i < n; ++i) {
          const int32_t base = u ? uorb_base + u->uorb_offset + static_cast<int32_t>(i * u->nested->uorb_size) : kNoOffset;
          const std::string elem = w.array_len ? path + "[" + std::to_string(i) + "]." : path + ".";
          if (!build(*w.nested, u ? u->nested : nullptr, base, elem, u == nullptr)) return false;
        }
        continue;
      }
      const uint32_t size = kind_size(w.kind);
      offset_ = align(offset_, size);
      CdrCodec::Op op{};
      op.wire_offset = offset_;
      op.uorb_offset = u ? uorb_base + u->uorb_offset : kNoOffset;
      op.count = static_cast<uint16_t>(n);
      op.elem_size = static_cast<uint8_t>(size);
      op.kind = w.kind;
      op.fill = fill_for(path);
      codec_.ops_.push_back(op);
      offset_ += size * n;
    }
    return true;
  }

  void collect_unsent(const MessageDesc &uorb, const MessageDesc *wire, const std::string &prefix) {
    for (const FieldDesc &u : uorb.field_span()) {
      const std::string path = prefix + u.name;
      const FieldDesc *w = field_named(wire, u.name);
      if (w == nullptr || is_dropped(path)) {
        codec_.unsent_.push_back(path);
      } else if (u.kind == FieldKind::Nested) {
        collect_unsent(*u.nested, w->nested, path + ".");
      }
    }
  }

  uint32_t size() const { return offset_; }
  const std::string &error() const { return error_; }

 private:
  static std::string describe(const FieldDesc &f) {
    std::string s = f.kind == FieldKind::Nested ? std::string(f.nested->ros_type) : kind_name(f.kind);
    if (f.array_len) s += "[" + std::to_string(f.array_len) + "]";
    return s;
  }
  bool is_dropped(const std::string &path) const {
    return std::find(options_.drop.begin(), options_.drop.end(), path) != options_.drop.end();
  }
  double fill_for(const std::string &path) const {
    for (const auto &[name, value] : options_.fill) {
      if (name == path) return value;
    }
    return 0.0;
  }

  CdrCodec &codec_;
  const MappingOptions &options_;
  uint32_t offset_{0};
  std::string error_;
};

Expected<CdrCodec> CdrCodec::create(const MessageDesc &uorb, const MessageDesc *wire, const MappingOptions &options) {
  if (!uorb.has_uorb_layout()) {
    return Expected<CdrCodec>::failure(std::string(uorb.ros_type) + " has no uORB layout (a wire-only type)");
  }
  CdrCodec codec;
  codec.uorb_ = &uorb;
  codec.wire_ = wire ? wire : &uorb;
  for (const std::string &d : options.drop) {
    if (field_named(codec.wire_, d.substr(0, d.find('.'))) == nullptr) {
      return Expected<CdrCodec>::failure("drop: no field '" + d + "' in " + codec.wire_->ros_type);
    }
  }
  for (const auto &[name, value] : options.fill) {
    const FieldDesc *f = field_named(codec.wire_, name);
    if (f == nullptr || f->kind == FieldKind::Nested) {
      return Expected<CdrCodec>::failure("fill: no primitive field '" + name + "' in " + codec.wire_->ros_type);
    }
    if (!std::isfinite(value) && f->kind != FieldKind::Float32 && f->kind != FieldKind::Float64) {
      return Expected<CdrCodec>::failure("fill: '" + name + "' is an integer field, the value must be finite");
    }
  }
  CodecBuilder builder(codec, options);
  if (!builder.build(*codec.wire_, &uorb, 0, "", false)) return Expected<CdrCodec>::failure(builder.error());
  builder.collect_unsent(uorb, codec.wire_, "");
  codec.body_size_ = builder.size();
  return codec;
}

uint32_t CdrCodec::serialize(const void *uorb_struct, uint8_t *out, uint32_t capacity) const {
  const uint32_t total = serialized_size();
  if (capacity < total) return 0;
  out[0] = 0x00;  // CDR_LE, no options
  out[1] = 0x01;
  out[2] = 0x00;
  out[3] = 0x00;
  uint8_t *body = out + kEncapsulationSize;
  std::memset(body, 0, body_size_);  // alignment padding is zero, as fastcdr leaves it
  const auto *src = static_cast<const uint8_t *>(uorb_struct);
  for (const Op &op : ops_) {
    uint8_t *dst = body + op.wire_offset;
    if (op.uorb_offset == kNoOffset) {
      for (uint32_t i = 0; i < op.count; ++i) write_fill(dst + i * op.elem_size, op.kind, op.fill);
    } else if (op.kind == FieldKind::Bool) {
      for (uint32_t i = 0; i < op.count; ++i) dst[i] = src[op.uorb_offset + i] != 0 ? 1 : 0;
    } else {
      std::memcpy(dst, src + op.uorb_offset, static_cast<size_t>(op.elem_size) * op.count);
    }
  }
  return total;
}

DecodeError CdrCodec::deserialize(const uint8_t *in, uint32_t len, void *uorb_struct) const {
  if (len < kEncapsulationSize) return DecodeError::Short;
  // Byte 1 is the representation id: 0x00 CDR_BE, 0x01 CDR_LE (PL_CDR and XCDR2 are refused).
  if (in[0] != 0x00 || in[1] > 0x01) return DecodeError::Encapsulation;
  const bool swap = in[1] == 0x00;
  if (len - kEncapsulationSize < body_size_) return DecodeError::Short;
  const uint8_t *body = in + kEncapsulationSize;
  auto *dst = static_cast<uint8_t *>(uorb_struct);
  std::memset(dst, 0, uorb_->uorb_size);
  for (const Op &op : ops_) {
    const uint8_t *src = body + op.wire_offset;
    if (op.kind == FieldKind::Bool) {
      for (uint32_t i = 0; i < op.count; ++i) {
        if (src[i] > 1) return DecodeError::Bool;
      }
    }
    if (op.uorb_offset == kNoOffset) continue;
    uint8_t *d = dst + op.uorb_offset;
    const size_t bytes = static_cast<size_t>(op.elem_size) * op.count;
    std::memcpy(d, src, bytes);
    if (swap && op.elem_size > 1) {
      for (uint32_t i = 0; i < op.count; ++i) std::reverse(d + i * op.elem_size, d + (i + 1) * op.elem_size);
    }
  }
  return DecodeError::None;
}

}  // namespace omnindt::dds
