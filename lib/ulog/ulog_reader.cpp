#include "ulog/ulog_reader.hpp"

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>

#include "ulog/ulog_messages.hpp"

namespace ulog {

namespace {

template <typename T>
T get(const uint8_t *p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

constexpr int kMaxNesting = 16;  // a format cycle in a hostile file must not recurse forever

}  // namespace

// ---------------------------------------------------------------- values

size_t Reader::primitive_size(const std::string &type) {
  static const std::map<std::string, size_t> kSizes = {
      {"int8_t", 1},  {"uint8_t", 1},  {"int16_t", 2}, {"uint16_t", 2}, {"int32_t", 4}, {"uint32_t", 4},
      {"int64_t", 8}, {"uint64_t", 8}, {"float", 4},   {"double", 8},   {"bool", 1},    {"char", 1}};
  const auto it = kSizes.find(type);
  return it == kSizes.end() ? 0 : it->second;
}

std::string Reader::format_value(const std::string &type, const uint8_t *p) {
  char buf[48];
  if (type == "float") {
    std::snprintf(buf, sizeof(buf), "%.9g", static_cast<double>(get<float>(p)));
  } else if (type == "double") {
    std::snprintf(buf, sizeof(buf), "%.17g", get<double>(p));
  } else if (type == "int8_t") {
    std::snprintf(buf, sizeof(buf), "%d", get<int8_t>(p));
  } else if (type == "uint8_t" || type == "bool" || type == "char") {
    std::snprintf(buf, sizeof(buf), "%u", get<uint8_t>(p));
  } else if (type == "int16_t") {
    std::snprintf(buf, sizeof(buf), "%d", get<int16_t>(p));
  } else if (type == "uint16_t") {
    std::snprintf(buf, sizeof(buf), "%u", get<uint16_t>(p));
  } else if (type == "int32_t") {
    std::snprintf(buf, sizeof(buf), "%" PRId32, get<int32_t>(p));
  } else if (type == "uint32_t") {
    std::snprintf(buf, sizeof(buf), "%" PRIu32, get<uint32_t>(p));
  } else if (type == "int64_t") {
    std::snprintf(buf, sizeof(buf), "%" PRId64, get<int64_t>(p));
  } else if (type == "uint64_t") {
    std::snprintf(buf, sizeof(buf), "%" PRIu64, get<uint64_t>(p));
  } else {
    return "?";
  }
  return buf;
}

double Reader::value_as_double(const std::string &type, const uint8_t *p) {
  if (type == "float") return static_cast<double>(get<float>(p));
  if (type == "double") return get<double>(p);
  if (type == "int8_t") return get<int8_t>(p);
  if (type == "uint8_t" || type == "bool" || type == "char") return get<uint8_t>(p);
  if (type == "int16_t") return get<int16_t>(p);
  if (type == "uint16_t") return get<uint16_t>(p);
  if (type == "int32_t") return get<int32_t>(p);
  if (type == "uint32_t") return get<uint32_t>(p);
  if (type == "int64_t") return static_cast<double>(get<int64_t>(p));
  if (type == "uint64_t") return static_cast<double>(get<uint64_t>(p));
  return std::numeric_limits<double>::quiet_NaN();
}

std::string KeyValue::as_string() const {
  if (type.rfind("char[", 0) == 0) return std::string(value.begin(), value.end());
  const size_t sz = Reader::primitive_size(type);
  if (sz == 0 || value.size() < sz) return "?";
  return Reader::format_value(type, value.data());
}

double KeyValue::as_double() const {
  const size_t sz = Reader::primitive_size(type);
  if (sz == 0 || value.size() < sz) return std::numeric_limits<double>::quiet_NaN();
  return Reader::value_as_double(type, value.data());
}

// ---------------------------------------------------------------- formats

omnindt::Expected<std::vector<FormatField>> Reader::parse_fields(const std::string &text) {
  using Result = omnindt::Expected<std::vector<FormatField>>;
  std::vector<FormatField> out;
  size_t pos = 0;
  while (pos < text.size()) {
    const size_t semi = text.find(';', pos);
    if (semi == std::string::npos) {
      return Result::failure("field without ';' in '" + text + "'");
    }
    const std::string item = text.substr(pos, semi - pos);
    pos = semi + 1;
    const size_t space = item.find(' ');
    if (space == std::string::npos || space == 0 || space + 1 >= item.size()) {
      return Result::failure("malformed field '" + item + "'");
    }
    FormatField f;
    f.type = item.substr(0, space);
    f.name = item.substr(space + 1);
    if (const size_t br = f.type.find('['); br != std::string::npos) {
      const size_t close = f.type.find(']', br);
      if (close != f.type.size() - 1) {
        return Result::failure("malformed array in '" + item + "'");
      }
      const std::string n = f.type.substr(br + 1, close - br - 1);
      char *end = nullptr;
      const long v = std::strtol(n.c_str(), &end, 10);
      if (n.empty() || *end != '\0' || v <= 0 || v > 65535) {
        return Result::failure("bad array size in '" + item + "'");
      }
      f.array_size = static_cast<int>(v);
      f.type = f.type.substr(0, br);
    }
    out.push_back(std::move(f));
  }
  return out;
}

size_t Reader::type_size(const std::string &type) const {
  // Iterative depth limit through a small recursive lambda.
  struct Impl {
    const Reader &r;
    size_t operator()(const std::string &t, int depth) const {
      if (const size_t p = primitive_size(t)) return p;
      if (depth > kMaxNesting) return 0;
      const auto it = r.formats_.find(t);
      if (it == r.formats_.end()) return 0;
      size_t total = 0;
      for (const FormatField &f : it->second.fields) {
        const size_t one = (*this)(f.type, depth + 1);
        if (one == 0) return 0;
        total += one * static_cast<size_t>(f.array_size > 0 ? f.array_size : 1);
      }
      return total;
    }
  };
  return Impl{*this}(type, 0);
}

omnindt::Status Reader::flatten_into(const std::string &format, const std::string &prefix, size_t base, int depth,
                                     std::vector<Column> &out) const {
  using omnindt::Status;
  if (depth > kMaxNesting) {
    return Status::failure("formats nested too deep (cycle?) at " + format);
  }
  const auto it = formats_.find(format);
  if (it == formats_.end()) {
    return Status::failure("no format '" + format + "'");
  }
  size_t offset = base;
  for (const FormatField &f : it->second.fields) {
    const size_t one = type_size(f.type);
    if (one == 0) {
      return Status::failure("unknown type '" + f.type + "' in format " + format);
    }
    const int count = f.array_size > 0 ? f.array_size : 1;
    if (f.name.rfind("_padding", 0) == 0) {
      offset += one * static_cast<size_t>(count);
      continue;
    }
    for (int i = 0; i < count; ++i) {
      std::string name = prefix + f.name;
      if (f.array_size > 0) name += "[" + std::to_string(i) + "]";
      if (primitive_size(f.type) > 0) {
        out.push_back(Column{name, f.type, offset});
      } else if (Status nested = flatten_into(f.type, name + ".", offset, depth + 1, out); !nested) {
        return nested;
      }
      offset += one;
    }
  }
  return Status::success();
}

omnindt::Expected<std::vector<Column>> Reader::flatten(const std::string &format) const {
  std::vector<Column> out;
  if (const omnindt::Status flattened = flatten_into(format, "", 0, 0, out); !flattened) {
    return omnindt::Expected<std::vector<Column>>::failure(flattened.error());
  }
  return out;
}

// ---------------------------------------------------------------- parsing

void Reader::warn(const std::string &w) {
  if (warnings_.size() < 100) warnings_.push_back(w);
}

omnindt::Status Reader::load_file(const std::string &path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return omnindt::Status::failure("cannot open " + path);
  }
  const std::vector<uint8_t> data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return parse(data.data(), data.size());
}

bool Reader::parse_key(const uint8_t *p, size_t n, size_t key_len, KeyValue &kv) {
  if (key_len > n) return false;
  const std::string key(reinterpret_cast<const char *>(p), key_len);
  const size_t space = key.find(' ');
  if (space == std::string::npos) return false;
  kv.type = key.substr(0, space);
  kv.name = key.substr(space + 1);
  kv.value.assign(p + key_len, p + n);
  return true;
}

const KeyValue *Reader::info(const std::string &name) const {
  for (const KeyValue &kv : infos_) {
    if (kv.name == name) return &kv;
  }
  return nullptr;
}

const KeyValue *Reader::parameter(const std::string &name) const {
  for (const KeyValue &kv : parameters_) {
    if (kv.name == name) return &kv;
  }
  return nullptr;
}

const LoggedSubscription *Reader::subscription(const std::string &name, uint8_t multi_id) const {
  for (const auto &[id, s] : subscriptions_) {
    if (s.message_name == name && s.multi_id == multi_id) return &s;
  }
  return nullptr;
}

bool Reader::parse_message(uint8_t type, const uint8_t *p, size_t n, bool in_data) {
  switch (static_cast<MsgType>(type)) {
    case MsgType::FlagBits:
      if (n < kFlagBitsPayload) return false;
      std::memcpy(compat_, p, 8);
      std::memcpy(incompat_, p + 8, 8);
      has_flag_bits_ = true;
      if (incompat_[0] & ~kIncompatFlag0DataAppended) warn("unknown incompatible flag bits set");
      return true;
    case MsgType::Format: {
      const std::string text(reinterpret_cast<const char *>(p), n);
      const size_t colon = text.find(':');
      if (colon == std::string::npos || colon == 0) return false;
      Format f;
      f.name = text.substr(0, colon);
      omnindt::Expected<std::vector<FormatField>> fields = parse_fields(text.substr(colon + 1));
      if (!fields) {
        warn("format " + f.name + ": " + fields.error());
        return true;
      }
      f.fields = std::move(fields).value();
      if (formats_.count(f.name)) warn("format " + f.name + " defined twice");
      formats_[f.name] = std::move(f);
      return true;
    }
    case MsgType::Info: {
      if (n < 1) return false;
      KeyValue kv;
      if (!parse_key(p + 1, n - 1, p[0], kv)) return false;
      infos_.push_back(std::move(kv));
      return true;
    }
    case MsgType::InfoMultiple: {
      if (n < 2) return false;
      KeyValue kv;
      if (!parse_key(p + 2, n - 2, p[1], kv)) return false;
      auto &list = multi_infos_[kv.name];
      if (p[0] != 0 && !list.empty()) {
        list.back().value.insert(list.back().value.end(), kv.value.begin(), kv.value.end());
      } else {
        list.push_back(std::move(kv));
      }
      return true;
    }
    case MsgType::Parameter: {
      if (n < 1) return false;
      KeyValue kv;
      if (!parse_key(p + 1, n - 1, p[0], kv)) return false;
      if (in_data) ++parameter_changes_;
      for (KeyValue &old : parameters_) {
        if (old.name == kv.name) {
          old = std::move(kv);
          return true;
        }
      }
      parameters_.push_back(std::move(kv));
      return true;
    }
    case MsgType::ParameterDefault: {
      if (n < 2) return false;
      DefaultParameter d;
      d.default_types = p[0];
      if (!parse_key(p + 2, n - 2, p[1], d.kv)) return false;
      default_parameters_.push_back(std::move(d));
      return true;
    }
    case MsgType::AddLogged: {
      if (n < 4) return false;
      LoggedSubscription s;
      s.multi_id = p[0];
      s.msg_id = get<uint16_t>(p + 1);
      s.message_name.assign(reinterpret_cast<const char *>(p + 3), n - 3);
      if (!formats_.count(s.message_name)) warn("subscription to " + s.message_name + " without a format");
      if (subscriptions_.count(s.msg_id)) warn("msg_id " + std::to_string(s.msg_id) + " subscribed twice");
      subscriptions_[s.msg_id] = std::move(s);
      return true;
    }
    case MsgType::RemoveLogged:
      return n >= 2;
    case MsgType::Data: {
      if (n < 2) return false;
      const uint16_t id = get<uint16_t>(p);
      auto it = subscriptions_.find(id);
      if (it == subscriptions_.end()) {
        warn("data for unknown msg_id " + std::to_string(id));
        return true;
      }
      if (n >= 10) last_data_timestamp_ = get<uint64_t>(p + 2);
      it->second.samples.emplace_back(p + 2, p + n);
      return true;
    }
    case MsgType::Logging: {
      if (n < 9) return false;
      LoggedString l;
      l.level = p[0];
      l.timestamp = get<uint64_t>(p + 1);
      l.text.assign(reinterpret_cast<const char *>(p + 9), n - 9);
      logged_.push_back(std::move(l));
      return true;
    }
    case MsgType::LoggingTagged: {
      if (n < 11) return false;
      LoggedString l;
      l.level = p[0];
      l.tag = get<uint16_t>(p + 1);
      l.timestamp = get<uint64_t>(p + 3);
      l.text.assign(reinterpret_cast<const char *>(p + 11), n - 11);
      logged_.push_back(std::move(l));
      return true;
    }
    case MsgType::Sync:
      if (n < 8 || std::memcmp(p, kSyncMagic, 8) != 0) return false;
      ++sync_count_;
      return true;
    case MsgType::Dropout:
      if (n < 2) return false;
      dropouts_.push_back(Dropout{get<uint16_t>(p), last_data_timestamp_});
      return true;
  }
  return true;  // unknown type: skip, as the spec requires
}

omnindt::Status Reader::parse(const uint8_t *data, size_t size) {
  *this = Reader{};
  if (size < kFileHeaderSize || std::memcmp(data, kMagic, sizeof(kMagic)) != 0) {
    return omnindt::Status::failure(size < kFileHeaderSize ? "file shorter than the ULog header"
                                                            : "not a ULog file (bad magic)");
  }
  version_ = data[7];
  if (version_ != kVersion) warn("file format version " + std::to_string(version_) + ", expected 1");
  start_timestamp_ = get<uint64_t>(data + 8);
  size_t pos = kFileHeaderSize;
  valid_bytes_ = pos;
  bool in_data = false;
  while (pos < size) {
    if (size - pos < kMessageHeaderSize) {
      truncated_ = true;
      break;
    }
    const size_t len = get<uint16_t>(data + pos);
    const uint8_t type = data[pos + 2];
    if (size - pos - kMessageHeaderSize < len) {
      truncated_ = true;
      break;
    }
    const uint8_t *payload = data + pos + kMessageHeaderSize;
    if (type == 'A' || type == 'D' || type == 'L' || type == 'C') in_data = true;
    if (!parse_message(type, payload, len, in_data)) {
      warn(std::string("malformed '") + static_cast<char>(type) + "' message at offset " + std::to_string(pos));
    }
    if (message_count_ == 0 && type != 'B') warn("first message is not the flag bits ('B')");
    ++message_count_;
    ++type_counts_[static_cast<char>(type)];
    pos += kMessageHeaderSize + len;
    valid_bytes_ = pos;
  }
  if (truncated_) warn("truncated after " + std::to_string(valid_bytes_) + " bytes (" + std::to_string(size - valid_bytes_) + " bytes of an incomplete message ignored)");
  return omnindt::Status::success();
}

}  // namespace ulog
