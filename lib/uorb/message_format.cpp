#include "uorb/message_format.hpp"

#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <ostream>

#include "uorb/topics/uorb_topics.hpp"

namespace uORB {

size_t primitive_size(std::string_view type) {
  struct Entry {
    const char *name;
    size_t size;
  };
  static constexpr Entry kTypes[] = {{"int8_t", 1},  {"uint8_t", 1},  {"int16_t", 2}, {"uint16_t", 2},
                                     {"int32_t", 4}, {"uint32_t", 4}, {"int64_t", 8}, {"uint64_t", 8},
                                     {"float", 4},   {"double", 8},   {"bool", 1},    {"char", 1}};
  for (const Entry &e : kTypes) {
    if (type == e.name) {
      return e.size;
    }
  }
  return 0;
}

omnindt::Expected<std::vector<FieldDescription>> parse_fields(std::string_view fields,
                                                              const std::function<size_t(std::string_view)> &nested_size) {
  using Result = omnindt::Expected<std::vector<FieldDescription>>;
  std::vector<FieldDescription> out;
  size_t offset = 0;
  while (!fields.empty()) {
    const size_t semi = fields.find(';');
    if (semi == std::string_view::npos) {
      return Result::failure("field without ';'");
    }
    std::string_view item = fields.substr(0, semi);
    fields.remove_prefix(semi + 1);
    const size_t space = item.find(' ');
    if (space == std::string_view::npos || space == 0 || space + 1 >= item.size()) {
      return Result::failure("malformed field '" + std::string(item) + "'");
    }
    FieldDescription f;
    std::string_view type = item.substr(0, space);
    f.name = std::string(item.substr(space + 1));
    if (const size_t bracket = type.find('['); bracket != std::string_view::npos) {
      const size_t close = type.find(']', bracket);
      if (close == std::string_view::npos || close != type.size() - 1) {
        return Result::failure("malformed array in '" + std::string(item) + "'");
      }
      f.array_size = std::atoi(std::string(type.substr(bracket + 1, close - bracket - 1)).c_str());
      if (f.array_size <= 0) {
        return Result::failure("bad array size in '" + std::string(item) + "'");
      }
      type = type.substr(0, bracket);
    }
    f.type = std::string(type);
    f.element_size = primitive_size(type);
    if (f.element_size == 0) {
      f.element_size = nested_size ? nested_size(type) : 0;
      if (f.element_size == 0) {
        return Result::failure("unknown type '" + f.type + "'");
      }
    }
    f.offset = offset;
    offset += f.element_size * static_cast<size_t>(f.array_size > 0 ? f.array_size : 1);
    out.push_back(std::move(f));
  }
  return out;
}

namespace {

size_t nested_from_topics(std::string_view name) {
  const orb_metadata *m = message_by_name(std::string(name).c_str());
  return m ? m->o_size : 0;
}

void print_value(std::ostream &out, const std::string &type, const unsigned char *p) {
  char buf[64];
  auto get = [p](auto v) {
    std::memcpy(&v, p, sizeof(v));
    return v;
  };
  if (type == "float") {
    std::snprintf(buf, sizeof(buf), "%.6g", static_cast<double>(get(0.0f)));
  } else if (type == "double") {
    std::snprintf(buf, sizeof(buf), "%.9g", get(0.0));
  } else if (type == "bool") {
    std::snprintf(buf, sizeof(buf), "%s", p[0] ? "True" : "False");
  } else if (type == "char") {
    std::snprintf(buf, sizeof(buf), "%c", p[0] ? static_cast<char>(p[0]) : ' ');
  } else if (type == "int8_t") {
    std::snprintf(buf, sizeof(buf), "%d", get(int8_t{}));
  } else if (type == "uint8_t") {
    std::snprintf(buf, sizeof(buf), "%u", get(uint8_t{}));
  } else if (type == "int16_t") {
    std::snprintf(buf, sizeof(buf), "%d", get(int16_t{}));
  } else if (type == "uint16_t") {
    std::snprintf(buf, sizeof(buf), "%u", get(uint16_t{}));
  } else if (type == "int32_t") {
    std::snprintf(buf, sizeof(buf), "%" PRId32, get(int32_t{}));
  } else if (type == "uint32_t") {
    std::snprintf(buf, sizeof(buf), "%" PRIu32, get(uint32_t{}));
  } else if (type == "int64_t") {
    std::snprintf(buf, sizeof(buf), "%" PRId64, get(int64_t{}));
  } else {
    std::snprintf(buf, sizeof(buf), "%" PRIu64, get(uint64_t{}));
  }
  out << buf;
}

void print_fields(std::ostream &out, const orb_metadata *meta, const unsigned char *data, int indent) {
  const omnindt::Expected<std::vector<FieldDescription>> parsed = parse_fields(meta->o_fields, nested_from_topics);
  if (!parsed) {
    out << std::string(static_cast<size_t>(indent), ' ') << "(unreadable format: " << parsed.error() << ")\n";
    return;
  }
  const std::vector<FieldDescription> &fields = parsed.value();
  const std::string pad(static_cast<size_t>(indent), ' ');
  for (const FieldDescription &f : fields) {
    if (f.name.rfind("_padding", 0) == 0) {
      continue;
    }
    const int count = f.array_size > 0 ? f.array_size : 1;
    if (primitive_size(f.type) == 0) {
      const orb_metadata *nested = message_by_name(f.type.c_str());
      for (int i = 0; i < count; ++i) {
        out << pad << f.name;
        if (f.array_size > 0) out << '[' << i << ']';
        out << " (" << f.type << "):\n";
        print_fields(out, nested, data + f.offset + f.element_size * static_cast<size_t>(i), indent + 4);
      }
      continue;
    }
    out << pad << f.name << ": ";
    if (f.type == "char" && f.array_size > 0) {
      out << '"' << std::string(reinterpret_cast<const char *>(data + f.offset), strnlen(reinterpret_cast<const char *>(data + f.offset), static_cast<size_t>(count))) << "\"\n";
      continue;
    }
    if (f.array_size > 0) out << '[';
    for (int i = 0; i < count; ++i) {
      if (i > 0) out << ", ";
      print_value(out, f.type, data + f.offset + f.element_size * static_cast<size_t>(i));
    }
    if (f.array_size > 0) out << ']';
    out << '\n';
  }
}

}  // namespace

void print_message(std::ostream &out, const orb_metadata *meta, const void *data) {
  print_fields(out, meta, static_cast<const unsigned char *>(data), 4);
}

}  // namespace uORB
