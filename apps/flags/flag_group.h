// One gflags registration per options struct (STYLE.md section 5: flags only
// in apps/, a flag's default is the struct's default). A FlagGroup<T> binds
// flags to the fields of one options struct T:
//
//   const FlagGroup<perception::ClusterOptions>& ClusterFlags() {
//     static const FlagGroup<perception::ClusterOptions> group("perception", "perception: clustering ...", {
//         Field("cluster_tolerance_m", "Algorithm 1 search radius, metres", &perception::ClusterOptions::tolerance_m),
//         ...});
//     return group;
//   }
//
// Every flag's default is read from a default-constructed T (no number is
// typed twice), Apply() writes the flags' current values into a struct, and
// a program registers the groups it uses (apps/flags/program.h), so every
// program that uses a module has the same flags with the same defaults.
// Adding a flag for a new field is one line in the group.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include <Eigen/Core>

#include "core/file_util.h"
#include "core/status.h"

namespace skygraph::flags {

// A flag's value in its gflags type (float fields are double flags, lists
// and structured values are string flags).
using FlagValue = std::variant<bool, int32_t, int64_t, double, std::string>;

// The value as gflags writes it (current_value; doubles "%.17g"): the text of
// the `setting : --name=value` lines of the .pos headers.
std::string GflagsText(const FlagValue& value);
// The value as a flag file should read it (doubles in their shortest exact form).
std::string ReadableText(const FlagValue& value);
// "bool", "int32", "int64", "double" or "string".
const char* TypeName(const FlagValue& value);

// Shortest decimal text that reads back as exactly v ("0.1", "-2.5", "12.8").
std::string FormatNumber(double v);
std::string FormatNumber(float v);

// A flag bound to field(s) of T. set() returns an error without the flag's
// name (FlagGroup::Apply adds "--name=text: "), or one that names it
// already ("--name=..." as ParseNumberList writes them).
template <typename T>
struct FlagSpec {
  std::string name;
  std::string help;
  std::function<FlagValue(const T&)> get;
  std::function<Status(const FlagValue&, T*)> set;
};

// A deprecated spelling of a flag of the same group: still accepted (its
// value goes to the flag, with a warning), listed apart in --help.
struct Alias {
  std::string alias;
  std::string flag;
};

class FlagGroupBase {
 public:
  struct Flag {
    std::string name;
    std::string help;
    FlagValue default_value;  // from a default-constructed options struct
  };
  FlagGroupBase(const FlagGroupBase&) = delete;
  FlagGroupBase& operator=(const FlagGroupBase&) = delete;
  virtual ~FlagGroupBase() = default;

  // summary.json "settings" section ("perception", "graph", ...).
  const std::string& section() const { return section_; }
  // The heading in --help and in the effective flag file.
  const std::string& title() const { return title_; }
  const std::vector<Flag>& flags() const { return flags_; }
  const std::vector<Alias>& aliases() const { return aliases_; }
  // Registers the flags and aliases with gflags; a second call does nothing.
  void Register() const;
  // The value of flags()[i]: what the command line set, else the default.
  FlagValue Current(size_t i) const;

 protected:
  FlagGroupBase(std::string section, std::string title, std::vector<Flag> flags, std::vector<Alias> aliases);

 private:
  size_t TypeSource(size_t i) const;  // the flag whose type and default storage i has
  struct Storage {  // gflags reads and writes these (current, default)
    bool b[2] = {false, false};
    int32_t i32[2] = {0, 0};
    int64_t i64[2] = {0, 0};
    double d[2] = {0.0, 0.0};
    std::string s[2];
  };
  std::string section_;
  std::string title_;
  std::string gflags_file_;  // what gflags lists the flags under (--helpfull, --helpxml <file>)
  std::vector<Flag> flags_;
  std::vector<Alias> aliases_;
  std::vector<std::string> alias_help_;
  std::vector<size_t> alias_target_;  // per alias, its flag's index
  mutable std::vector<Storage> storage_;  // flags_, then aliases_; never resized (gflags keeps pointers)
  mutable bool registered_ = false;
};

// What gflags lists our flags' file as: this prefix and the group's title.
inline constexpr char kGflagsFilePrefix[] = "skygraph: ";

template <typename T>
class FlagGroup : public FlagGroupBase {
 public:
  FlagGroup(std::string section, std::string title, std::vector<FlagSpec<T>> specs, std::vector<Alias> aliases = {})
      : FlagGroupBase(std::move(section), std::move(title), Defaults(specs), std::move(aliases)),
        specs_(std::move(specs)) {}

  // Writes every flag's current value into *options; an error names the
  // flag and its text: "--bus_size_m=12,2: expected 3 comma-separated numbers".
  Status Apply(T* options) const {
    for (size_t i = 0; i < specs_.size(); ++i) {
      const FlagValue value = Current(i);
      Status st = specs_[i].set(value, options);
      if (st.ok()) continue;
      const std::string named = "--" + specs_[i].name + "=";
      if (st.message().compare(0, named.size(), named) == 0) return st;
      return Status::Error(named + ReadableText(value) + ": " + st.message());
    }
    return Status::Ok();
  }
  // The flags' values as *options holds them.
  std::vector<FlagValue> Values(const T& options) const {
    std::vector<FlagValue> out;
    for (const FlagSpec<T>& s : specs_) out.push_back(s.get(options));
    return out;
  }

 private:
  static std::vector<Flag> Defaults(const std::vector<FlagSpec<T>>& specs) {
    const T defaults;
    std::vector<Flag> out;
    for (const FlagSpec<T>& s : specs) out.push_back(Flag{s.name, s.help, s.get(defaults)});
    return out;
  }
  std::vector<FlagSpec<T>> specs_;
};

namespace internal {

template <typename P>
struct MemberOf;
template <typename C, typename F>
struct MemberOf<F C::*> {
  using Class = C;
};
template <typename First, typename... Rest>
using ClassOf = typename MemberOf<First>::Class;

// object.*p1.*p2...: a field reached through nested structs.
template <typename C, typename... M>
decltype(auto) Member(C& object, M... path) {
  return (object .* ... .* path);
}

FlagValue ToFlag(bool v);
FlagValue ToFlag(int32_t v);
FlagValue ToFlag(int64_t v);
FlagValue ToFlag(double v);
FlagValue ToFlag(float v);
FlagValue ToFlag(const std::string& v);
FlagValue ToFlag(const std::vector<std::string>& v);  // comma separated
Status FromFlag(const FlagValue& v, bool* out);
Status FromFlag(const FlagValue& v, int32_t* out);
Status FromFlag(const FlagValue& v, int64_t* out);
Status FromFlag(const FlagValue& v, double* out);  // finite
Status FromFlag(const FlagValue& v, float* out);   // finite, in float range
Status FromFlag(const FlagValue& v, std::string* out);
Status FromFlag(const FlagValue& v, std::vector<std::string>* out);  // SplitList(',')
const std::string& Text(const FlagValue& v);  // a string flag's text (programmer error otherwise)
std::string JoinChoices(const std::vector<std::string>& names);  // "a, b or c"

}  // namespace internal

// A field (through nested structs: Field("weight_a", help, &SnapshotOptions::paper,
// &PaperWeightingOptions::a)) of type bool, int, int64_t, double, float
// (a double flag), std::string or std::vector<std::string> (comma separated).
template <typename First, typename... Rest>
FlagSpec<internal::ClassOf<First>> Field(std::string name, std::string help, First first, Rest... rest) {
  using C = internal::ClassOf<First>;
  FlagSpec<C> spec{std::move(name), std::move(help), nullptr, nullptr};
  spec.get = [=](const C& o) { return internal::ToFlag(internal::Member(o, first, rest...)); };
  spec.set = [=](const FlagValue& v, C* o) { return internal::FromFlag(v, &internal::Member(*o, first, rest...)); };
  return spec;
}

// An enum field as a string flag with the given spellings.
template <typename E, typename First, typename... Rest>
FlagSpec<internal::ClassOf<First>> Choice(std::string name, std::string help,
                                          std::vector<std::pair<std::string, E>> choices, First first, Rest... rest) {
  using C = internal::ClassOf<First>;
  FlagSpec<C> spec{std::move(name), std::move(help), nullptr, nullptr};
  spec.get = [=](const C& o) -> FlagValue {
    for (const auto& [text, value] : choices) {
      if (value == internal::Member(o, first, rest...)) return text;
    }
    LOG(FATAL) << "flag value without a spelling";
    return std::string();
  };
  spec.set = [=](const FlagValue& v, C* o) {
    std::vector<std::string> names;
    for (const auto& [text, value] : choices) {
      if (text == internal::Text(v)) {
        internal::Member(*o, first, rest...) = value;
        return Status::Ok();
      }
      names.push_back(text);
    }
    return Status::Error("expected " + internal::JoinChoices(names));
  };
  return spec;
}
// The same with the module's own names: Choice("weighting", help,
// WeightingModelName, {WeightingModel::kPaper, ...}, &SnapshotOptions::weighting).
template <typename E, typename First, typename... Rest>
FlagSpec<internal::ClassOf<First>> Choice(std::string name, std::string help, const char* (*name_of)(E),
                                          const std::vector<E>& values, First first, Rest... rest) {
  std::vector<std::pair<std::string, E>> choices;
  for (const E v : values) choices.emplace_back(name_of(v), v);
  return Choice(std::move(name), std::move(help), std::move(choices), first, rest...);
}

// Comma-separated numbers, one per member (a range "min,max", a size "l,w,h").
template <typename C, typename F>
FlagSpec<C> Numbers(std::string name, std::string help, std::vector<F C::*> members) {
  static_assert(std::is_floating_point_v<F>, "Numbers() binds double or float members");
  FlagSpec<C> spec{name, std::move(help), nullptr, nullptr};
  spec.get = [=](const C& o) -> FlagValue {
    std::string text;
    for (size_t i = 0; i < members.size(); ++i) text += (i ? "," : "") + FormatNumber(o.*members[i]);
    return text;
  };
  spec.set = [=](const FlagValue& v, C* o) {
    auto numbers = ParseNumberList(name, internal::Text(v), members.size());
    if (!numbers.ok()) return numbers.status();
    for (size_t i = 0; i < members.size(); ++i) {
      Status st = internal::FromFlag(FlagValue(numbers.value()[i]), &(o->*members[i]));
      if (!st.ok()) return st;
    }
    return Status::Ok();
  };
  return spec;
}

// Anything else: the value the struct holds as flag value V, and the reverse.
template <typename C, typename V>
FlagSpec<C> Custom(std::string name, std::string help, std::function<V(const C&)> get,
                   std::function<Status(const V&, C*)> set) {
  FlagSpec<C> spec{std::move(name), std::move(help), nullptr, nullptr};
  spec.get = [get](const C& o) -> FlagValue { return FlagValue(std::in_place_type<V>, get(o)); };
  spec.set = [set](const FlagValue& v, C* o) {
    const V* value = std::get_if<V>(&v);
    CHECK(value != nullptr) << "flag of another type";
    return set(*value, o);
  };
  return spec;
}

namespace internal {
// The numbers of an optional value as text ("" when unset) and back.
inline std::string JoinNumbers(const double* v, size_t n) {
  std::string text;
  for (size_t i = 0; i < n; ++i) text += (i ? "," : "") + FormatNumber(v[i]);
  return text;
}
inline Status SplitNumbers(const std::string& name, const std::string& text, size_t n, double* out) {
  auto numbers = ParseNumberList(name, text, n);
  if (!numbers.ok()) return numbers.status();
  for (size_t i = 0; i < n; ++i) out[i] = numbers.value()[i];
  return Status::Ok();
}
template <typename V>
struct OptionalNumbers;  // the numbers of an optional field's value type
template <>
struct OptionalNumbers<double> {
  static constexpr size_t kCount = 1;
  static const double* Data(const double& v) { return &v; }
  static double* Data(double& v) { return &v; }
};
template <size_t N>
struct OptionalNumbers<std::array<double, N>> {
  static constexpr size_t kCount = N;
  static const double* Data(const std::array<double, N>& v) { return v.data(); }
  static double* Data(std::array<double, N>& v) { return v.data(); }
};
template <int N>
struct OptionalNumbers<Eigen::Matrix<double, N, 1>> {
  static constexpr size_t kCount = N;
  static const double* Data(const Eigen::Matrix<double, N, 1>& v) { return v.data(); }
  static double* Data(Eigen::Matrix<double, N, 1>& v) { return v.data(); }
};
}  // namespace internal

// An optional field (std::optional of double, std::array<double, N> or an
// Eigen vector) as a string flag of comma-separated numbers; "" leaves it
// unset (an override of rig.flags, a value taken from a file otherwise).
template <typename First, typename... Rest>
FlagSpec<internal::ClassOf<First>> Optional(std::string name, std::string help, First first, Rest... rest) {
  using C = internal::ClassOf<First>;
  using O = std::decay_t<decltype(internal::Member(std::declval<C&>(), first, rest...))>;
  using V = typename O::value_type;
  using N = internal::OptionalNumbers<V>;
  FlagSpec<C> spec{name, std::move(help), nullptr, nullptr};
  spec.get = [=](const C& o) -> FlagValue {
    const O& value = internal::Member(o, first, rest...);
    return value ? internal::JoinNumbers(N::Data(*value), N::kCount) : std::string();
  };
  spec.set = [=](const FlagValue& v, C* o) {
    O& value = internal::Member(*o, first, rest...);
    const std::string& text = internal::Text(v);
    if (text.empty()) {
      value.reset();
      return Status::Ok();
    }
    V parsed{};
    const Status st = internal::SplitNumbers(name, text, N::kCount, N::Data(parsed));
    if (st.ok()) value = parsed;
    return st;
  };
  return spec;
}

// The error of a module's Validate() ("" when valid) as a Result.
template <typename T>
Result<T> Validated(T options) {
  const std::string invalid = options.Validate();
  if (!invalid.empty()) return Result<T>::Error(invalid);
  return options;
}

// A default-constructed T with the group's flags applied, validated.
template <typename T>
Result<T> OptionsFromFlags(const FlagGroup<T>& group) {
  T options{};
  const Status st = group.Apply(&options);
  if (!st.ok()) return st;
  return Validated(std::move(options));
}

}  // namespace skygraph::flags
