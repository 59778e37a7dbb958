#include "apps/import/ros_message.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>

#include "core/file_util.h"

namespace skygraph::import {
namespace {

constexpr int kMaxDepth = 32;  // nesting deeper than this is a cyclic definition

// Bytes of a fixed-size primitive; 0 for string, -1 for a non-primitive.
int PrimitiveSize(const std::string& t) {
  if (t == "bool" || t == "byte" || t == "char" || t == "int8" || t == "uint8") return 1;
  if (t == "int16" || t == "uint16") return 2;
  if (t == "int32" || t == "uint32" || t == "float32") return 4;
  if (t == "int64" || t == "uint64" || t == "float64" || t == "time" || t == "duration") return 8;
  if (t == "string") return 0;
  return -1;
}

std::string Trim(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const size_t e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

bool IsIdentifier(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  }
  return true;
}

std::string PackageOf(const std::string& type) {
  const size_t slash = type.find('/');
  return slash == std::string::npos ? "" : type.substr(0, slash);
}

template <typename T>
T Load(const uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));  // ROS 1 serialization is little-endian, as this host
  return v;
}

double PrimitiveValue(const std::string& t, const uint8_t* p) {
  if (t == "bool" || t == "uint8" || t == "char") return p[0];
  if (t == "byte" || t == "int8") return static_cast<int8_t>(p[0]);
  if (t == "int16") return Load<int16_t>(p);
  if (t == "uint16") return Load<uint16_t>(p);
  if (t == "int32") return Load<int32_t>(p);
  if (t == "uint32") return Load<uint32_t>(p);
  if (t == "int64") return static_cast<double>(Load<int64_t>(p));
  if (t == "uint64") return static_cast<double>(Load<uint64_t>(p));
  if (t == "float32") return Load<float>(p);
  return Load<double>(p);  // float64
}

}  // namespace

Result<double> DecodedMessage::Number(const std::string& path) const {
  const auto it = values_.find(path);
  if (it == values_.end()) return Result<double>::Error(datatype_ + " has no field '" + path + "'");
  if (it->second.kind != FieldValue::Kind::kNumber) {
    return Result<double>::Error(datatype_ + ": field '" + path + "' is not a number");
  }
  return it->second.number;
}

Result<FieldValue> DecodedMessage::Time(const std::string& path) const {
  const auto it = values_.find(path);
  if (it == values_.end()) return Result<FieldValue>::Error(datatype_ + " has no field '" + path + "'");
  if (it->second.kind != FieldValue::Kind::kTime) {
    return Result<FieldValue>::Error(datatype_ + ": field '" + path + "' is not a time");
  }
  return it->second;
}

Result<MessageSchema> MessageSchema::Parse(const std::string& datatype, const std::string& definition) {
  using R = Result<MessageSchema>;
  if (datatype.find('/') == std::string::npos) return R::Error("message type '" + datatype + "': expected package/Type");
  MessageSchema schema;
  schema.datatype_ = datatype;
  std::string current = datatype;
  schema.types_[current];
  bool expect_msg_line = false;
  int line_no = 0;
  for (const std::string& raw : SplitFields(definition, '\n')) {
    ++line_no;
    const std::string where = datatype + " definition line " + std::to_string(line_no) + ": ";
    if (raw.rfind("==========", 0) == 0) {
      expect_msg_line = true;
      continue;
    }
    std::string line = raw;
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line = line.substr(0, hash);
    line = Trim(line);
    if (line.empty()) continue;
    if (expect_msg_line) {
      if (line.rfind("MSG:", 0) != 0) return R::Error(where + "expected 'MSG: package/Type' after a separator line");
      current = Trim(line.substr(4));
      if (current.find('/') == std::string::npos) return R::Error(where + "'" + current + "': expected package/Type");
      if (schema.types_.count(current)) return R::Error(where + "type " + current + " defined twice");
      schema.types_[current];
      expect_msg_line = false;
      continue;
    }
    const size_t space = line.find_first_of(" \t");
    if (space == std::string::npos) return R::Error(where + "expected 'type name', found '" + line + "'");
    std::string type = line.substr(0, space);
    const std::string rest = Trim(line.substr(space));
    if (rest.find('=') != std::string::npos) continue;  // a constant
    if (!IsIdentifier(rest)) return R::Error(where + "bad field name '" + rest + "'");
    Field f;
    f.name = rest;
    const size_t bracket = type.find('[');
    if (bracket != std::string::npos) {
      if (type.back() != ']') return R::Error(where + "bad array type '" + type + "'");
      const std::string n = type.substr(bracket + 1, type.size() - bracket - 2);
      type = type.substr(0, bracket);
      if (n.empty()) {
        f.array = 0;
      } else {
        char* end = nullptr;
        const long v = std::strtol(n.c_str(), &end, 10);
        if (*end != '\0' || v <= 0 || v > 1000000) return R::Error(where + "bad array length '" + n + "'");
        f.array = static_cast<int>(v);
      }
    }
    f.primitive = PrimitiveSize(type) >= 0;
    if (f.primitive) {
      f.type = type;
    } else if (type == "Header") {
      f.type = "std_msgs/Header";
    } else if (type.find('/') != std::string::npos) {
      f.type = type;
    } else {
      f.type = PackageOf(current) + "/" + type;
    }
    schema.types_[current].push_back(f);
  }
  for (const auto& [name, fields] : schema.types_) {
    for (const Field& f : fields) {
      if (!f.primitive && !schema.types_.count(f.type)) {
        return R::Error(datatype + ": " + name + "." + f.name + " has type " + f.type +
                        ", which the message definition does not define");
      }
    }
  }
  return schema;
}

bool MessageSchema::HasScalar(const std::string& path) const {
  std::string type = datatype_;
  const std::vector<std::string> parts = SplitFields(path, '.');
  for (size_t i = 0; i < parts.size(); ++i) {
    const auto it = types_.find(type);
    if (it == types_.end()) return false;
    const Field* found = nullptr;
    for (const Field& f : it->second) {
      if (f.name == parts[i]) found = &f;
    }
    if (found == nullptr || found->array >= 0) return false;
    const bool last = i + 1 == parts.size();
    if (last) return found->primitive;
    if (found->primitive) return false;
    type = found->type;
  }
  return false;
}

Status MessageSchema::Require(const std::vector<std::string>& paths) const {
  for (const std::string& p : paths) {
    if (!HasScalar(p)) return Status::Error(datatype_ + " (as the bag defines it) has no scalar field '" + p + "'");
  }
  return Status::Ok();
}

Status MessageSchema::Walk(const std::string& type, const std::string& prefix, bool keep, const uint8_t* data,
                           size_t size, size_t* pos, DecodedMessage* out) const {
  if (std::count(prefix.begin(), prefix.end(), '.') > kMaxDepth) {
    return Status::Error(datatype_ + ": nesting deeper than " + std::to_string(kMaxDepth) + " (cyclic definition?)");
  }
  const std::vector<Field>& fields = types_.at(type);
  for (const Field& f : fields) {
    const std::string path = prefix + f.name;
    auto need = [&](size_t n) -> Status {
      if (n > size - *pos) {
        return Status::Error(datatype_ + ": message of " + std::to_string(size) + " bytes ends inside field '" + path +
                             "' (at byte " + std::to_string(*pos) + ")");
      }
      return Status::Ok();
    };
    size_t count = 1;
    if (f.array == 0) {
      if (Status s = need(4); !s.ok()) return s;
      count = Load<uint32_t>(data + *pos);
      *pos += 4;
    } else if (f.array > 0) {
      count = static_cast<size_t>(f.array);
    }
    const bool keep_this = keep && f.array < 0;
    if (f.primitive) {
      const int psize = PrimitiveSize(f.type);
      if (psize > 0) {
        if (count > (size - *pos) / static_cast<size_t>(psize)) return need(size - *pos + 1);
        if (keep_this) {
          FieldValue v;
          if (f.type == "time" || f.type == "duration") {
            v.kind = FieldValue::Kind::kTime;
            if (f.type == "time") {
              v.sec = Load<uint32_t>(data + *pos);
              v.nsec = Load<uint32_t>(data + *pos + 4);
            } else {
              v.sec = Load<int32_t>(data + *pos);
              v.nsec = Load<int32_t>(data + *pos + 4);
            }
          } else {
            v.number = PrimitiveValue(f.type, data + *pos);
          }
          out->values_[path] = v;
        }
        *pos += count * static_cast<size_t>(psize);
      } else {  // string
        for (size_t i = 0; i < count; ++i) {
          if (Status s = need(4); !s.ok()) return s;
          const uint32_t len = Load<uint32_t>(data + *pos);
          *pos += 4;
          if (Status s = need(len); !s.ok()) return s;
          if (keep_this) {
            FieldValue v;
            v.kind = FieldValue::Kind::kString;
            v.text.assign(reinterpret_cast<const char*>(data + *pos), len);
            out->values_[path] = v;
          }
          *pos += len;
        }
      }
    } else {
      for (size_t i = 0; i < count; ++i) {
        if (Status s = Walk(f.type, path + ".", keep_this, data, size, pos, out); !s.ok()) return s;
      }
    }
  }
  return Status::Ok();
}

Result<DecodedMessage> MessageSchema::Decode(const uint8_t* data, size_t size) const {
  DecodedMessage out;
  out.datatype_ = datatype_;
  size_t pos = 0;
  if (Status s = Walk(datatype_, "", true, data, size, &pos, &out); !s.ok()) return s;
  if (pos != size) {
    return Result<DecodedMessage>::Error(datatype_ + ": message has " + std::to_string(size) + " bytes, its definition " +
                                         std::to_string(pos) + " (definition and data disagree)");
  }
  return out;
}

}  // namespace skygraph::import
