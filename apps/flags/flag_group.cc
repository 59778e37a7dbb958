#include "apps/flags/flag_group.h"

#include <charconv>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include <gflags/gflags.h>

#include "core/file_util.h"

namespace skygraph::flags {

std::string GflagsText(const FlagValue& value) {
  char buf[64];
  switch (value.index()) {
    case 0: return std::get<bool>(value) ? "true" : "false";
    case 1: std::snprintf(buf, sizeof(buf), "%" PRId32, std::get<int32_t>(value)); return buf;
    case 2: std::snprintf(buf, sizeof(buf), "%" PRId64, std::get<int64_t>(value)); return buf;
    case 3: std::snprintf(buf, sizeof(buf), "%.17g", std::get<double>(value)); return buf;
    default: return std::get<std::string>(value);
  }
}

std::string ReadableText(const FlagValue& value) {
  if (const double* d = std::get_if<double>(&value)) return FormatNumber(*d);
  return GflagsText(value);
}

const char* TypeName(const FlagValue& value) {
  static const char* const kNames[] = {"bool", "int32", "int64", "double", "string"};
  return kNames[value.index()];
}

// std::to_chars: the shortest text that reads back exactly, fixed or
// scientific, whichever is shorter ("20", "0.05", "1e+06").
std::string FormatNumber(double v) {
  char buf[64];
  const auto end = std::to_chars(buf, buf + sizeof(buf), v).ptr;
  return std::string(buf, end);
}

std::string FormatNumber(float v) {
  char buf[64];
  const auto end = std::to_chars(buf, buf + sizeof(buf), v).ptr;
  return std::string(buf, end);
}

FlagGroupBase::FlagGroupBase(std::string section, std::string title, std::vector<Flag> flags,
                             std::vector<Alias> aliases)
    : section_(std::move(section)),
      title_(std::move(title)),
      gflags_file_(kGflagsFilePrefix + title_),
      flags_(std::move(flags)),
      aliases_(std::move(aliases)),
      storage_(flags_.size() + aliases_.size()) {
  for (const Alias& a : aliases_) {
    alias_help_.push_back("deprecated alias of --" + a.flag);
    size_t target = flags_.size();
    for (size_t k = 0; k < flags_.size(); ++k) {
      if (flags_[k].name == a.flag) target = k;
    }
    CHECK_LT(target, flags_.size()) << "alias --" << a.alias << " of an unknown flag --" << a.flag;
    alias_target_.push_back(target);
  }
  // Both slots start at the default; an alias has its flag's default.
  for (size_t i = 0; i < storage_.size(); ++i) {
    const FlagValue& v = flags_[TypeSource(i)].default_value;
    Storage& s = storage_[i];
    for (int k = 0; k < 2; ++k) {
      switch (v.index()) {
        case 0: s.b[k] = std::get<bool>(v); break;
        case 1: s.i32[k] = std::get<int32_t>(v); break;
        case 2: s.i64[k] = std::get<int64_t>(v); break;
        case 3: s.d[k] = std::get<double>(v); break;
        default: s.s[k] = std::get<std::string>(v); break;
      }
    }
  }
}

size_t FlagGroupBase::TypeSource(size_t i) const { return i < flags_.size() ? i : alias_target_[i - flags_.size()]; }

void FlagGroupBase::Register() const {
  if (registered_) return;
  registered_ = true;
  for (size_t i = 0; i < storage_.size(); ++i) {
    const bool alias = i >= flags_.size();
    const std::string& name = alias ? aliases_[i - flags_.size()].alias : flags_[i].name;
    const std::string& help = alias ? alias_help_[i - flags_.size()] : flags_[i].help;
    Storage& s = storage_[i];
    // gflags keeps the name, help and file pointers and the storage: all
    // live as long as this (static) group and are never moved.
    switch (flags_[TypeSource(i)].default_value.index()) {
      case 0: gflags::FlagRegisterer(name.c_str(), help.c_str(), gflags_file_.c_str(), &s.b[0], &s.b[1]); break;
      case 1: gflags::FlagRegisterer(name.c_str(), help.c_str(), gflags_file_.c_str(), &s.i32[0], &s.i32[1]); break;
      case 2: gflags::FlagRegisterer(name.c_str(), help.c_str(), gflags_file_.c_str(), &s.i64[0], &s.i64[1]); break;
      case 3: gflags::FlagRegisterer(name.c_str(), help.c_str(), gflags_file_.c_str(), &s.d[0], &s.d[1]); break;
      default: gflags::FlagRegisterer(name.c_str(), help.c_str(), gflags_file_.c_str(), &s.s[0], &s.s[1]); break;
    }
  }
}

FlagValue FlagGroupBase::Current(size_t i) const {
  CHECK_LT(i, flags_.size());
  const Storage& s = storage_[i];
  switch (flags_[i].default_value.index()) {
    case 0: return s.b[0];
    case 1: return s.i32[0];
    case 2: return s.i64[0];
    case 3: return s.d[0];
    default: return s.s[0];
  }
}

namespace internal {

FlagValue ToFlag(bool v) { return v; }
FlagValue ToFlag(int32_t v) { return v; }
FlagValue ToFlag(int64_t v) { return v; }
FlagValue ToFlag(double v) { return v; }
// The double that prints as the float's shortest text (0.06f -> 0.06, not 0.0599999986).
FlagValue ToFlag(float v) { return std::strtod(FormatNumber(v).c_str(), nullptr); }
FlagValue ToFlag(const std::string& v) { return v; }
FlagValue ToFlag(const std::vector<std::string>& v) {
  std::string text;
  for (size_t i = 0; i < v.size(); ++i) text += (i ? "," : "") + v[i];
  return text;
}

namespace {
template <typename V>
const V& Get(const FlagValue& v) {
  const V* p = std::get_if<V>(&v);
  CHECK(p != nullptr) << "flag of another type";
  return *p;
}
}  // namespace

Status FromFlag(const FlagValue& v, bool* out) {
  *out = Get<bool>(v);
  return Status::Ok();
}
Status FromFlag(const FlagValue& v, int32_t* out) {
  *out = Get<int32_t>(v);
  return Status::Ok();
}
Status FromFlag(const FlagValue& v, int64_t* out) {
  *out = Get<int64_t>(v);
  return Status::Ok();
}
Status FromFlag(const FlagValue& v, double* out) {
  const double d = Get<double>(v);
  if (!std::isfinite(d)) return Status::Error("expected a finite number");
  *out = d;
  return Status::Ok();
}
Status FromFlag(const FlagValue& v, float* out) {
  const double d = Get<double>(v);
  if (!std::isfinite(d) || std::abs(d) > std::numeric_limits<float>::max()) {
    return Status::Error("expected a finite number");
  }
  *out = static_cast<float>(d);
  return Status::Ok();
}
Status FromFlag(const FlagValue& v, std::string* out) {
  *out = Get<std::string>(v);
  return Status::Ok();
}
Status FromFlag(const FlagValue& v, std::vector<std::string>* out) {
  *out = SplitList(Get<std::string>(v), ',');
  return Status::Ok();
}
const std::string& Text(const FlagValue& v) { return Get<std::string>(v); }

std::string JoinChoices(const std::vector<std::string>& names) {
  std::string out;
  for (size_t i = 0; i < names.size(); ++i) {
    if (i > 0) out += i + 1 == names.size() ? " or " : ", ";
    out += names[i];
  }
  return out;
}

}  // namespace internal
}  // namespace skygraph::flags
