// Options that can be set and are recorded, with one mechanism for every component.
//
// An Options struct lists its fields once, beside their documented defaults:
//
//   struct FooOptions {
//     double rate_hz = 100.0;  // what it does, when to change it
//     BarOptions bar;
//     enum class Mode { kA, kB };
//     Mode mode = Mode::kA;
//
//     template <typename Visitor>
//     void VisitFields(Visitor& v) {
//       v.Field("rate_hz", rate_hz, "sample rate [Hz]");
//       v.Group("bar", bar);                                  // BarOptions has VisitFields too
//       v.Enum("mode", mode, {{"a", Mode::kA}, {"b", Mode::kB}}, "which mode");
//     }
//   };
//
// The struct itself needs no include for this (the visitor is a template parameter), so
// every layer can declare its options; the visitors below, which need yaml-cpp and
// nlohmann-json, give each such struct without further code:
//   * ApplyOptions: settings from a YAML map (nested maps or dotted keys, `bar.x: 1`) or
//     from `key=value` text (a command line's --set), later settings winning; an unknown key
//     or an unreadable value throws OptionsError naming where it came from (file and line,
//     or the --set text) and, for an unknown key, listing the valid ones;
//   * OptionsToJson: the effective options, recorded next to every result;
//   * OptionKeys: key, current value and help of every field, for --help style listings.
// A field may take a fourth argument, a callable run after the field is set from a setting
// (returning false rejects the value): a preset that fills other fields, e.g. the camera.
// Keys may contain dots themselves ("physics.kp": a flat list over nested members).
// Field types: double, float, int, int64_t, size_t, bool, std::string, fixed-size Eigen
// vectors (a YAML sequence, or "x,y,z" text) and enums through Enum's name table.
#ifndef FREEDOG_DATASETS_OPTIONS_IO_H_
#define FREEDOG_DATASETS_OPTIONS_IO_H_

#include <cstdint>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>
#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace freedog {

class OptionsError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// One setting: a dotted key relative to the options it is applied to, its value (a YAML
// scalar or sequence) and where it came from, for error messages ("bench.yaml:12",
// "--set estimator.fused_leg_imu.node_period_s=0.2").
struct OptionSetting {
  std::string key;
  YAML::Node value;
  std::string source;
};
using OptionSettings = std::vector<OptionSetting>;

// Every leaf of a YAML map as a setting: nested maps become dotted keys; scalars and
// sequences are values. `file` names the source (with the node's line). Throws
// OptionsError when `map` is not a map (a null node gives no settings).
OptionSettings SettingsFromYaml(const YAML::Node& map, const std::string& file);
// Loads a YAML file of settings (a map); a missing file or a syntax error throws OptionsError.
OptionSettings SettingsFromYamlFile(const std::string& path);
// "key=value" (value read as YAML, so 0.3, true, [1, 2, 3] and text all work). `source`
// names the origin in errors (default: the text itself).
OptionSetting SettingFromText(const std::string& key_value, const std::string& source = "");
// The settings whose key starts with `prefix` + ".", with that part removed.
OptionSettings SettingsUnder(const OptionSettings& settings, const std::string& prefix);

// A field as listed by OptionKeys.
struct OptionKey {
  std::string key;    // dotted
  std::string value;  // current value as text
  std::string help;
};

namespace options_detail {

template <typename T>
struct IsEigenVector : std::false_type {};
template <typename S, int N>
struct IsEigenVector<Eigen::Matrix<S, N, 1>> : std::true_type {};

// Scalar readers and writers (options_io.cc): strict, the whole text must be read.
bool ReadScalar(const YAML::Node& node, double* v);
bool ReadScalar(const YAML::Node& node, float* v);
bool ReadScalar(const YAML::Node& node, int* v);
bool ReadScalar(const YAML::Node& node, int64_t* v);
bool ReadScalar(const YAML::Node& node, size_t* v);
bool ReadScalar(const YAML::Node& node, bool* v);
bool ReadScalar(const YAML::Node& node, std::string* v);
std::string ScalarText(double v);
inline std::string ScalarText(float v) { return ScalarText(static_cast<double>(v)); }
inline std::string ScalarText(int v) { return std::to_string(v); }
inline std::string ScalarText(int64_t v) { return std::to_string(v); }
inline std::string ScalarText(size_t v) { return std::to_string(v); }
inline std::string ScalarText(bool v) { return v ? "true" : "false"; }
inline std::string ScalarText(const std::string& v) { return v; }
// A sequence node, or a scalar "x,y,z", as its elements.
std::vector<YAML::Node> VectorElements(const YAML::Node& node);
[[noreturn]] void FailValue(const OptionSetting& setting, const std::string& expected);
[[noreturn]] void FailUnknown(const OptionSetting& setting, const std::vector<std::string>& valid);
std::string JoinNames(const std::vector<std::string>& names);

template <typename T>
bool ReadValue(const YAML::Node& node, T* value) {
  if constexpr (IsEigenVector<T>::value) {
    const std::vector<YAML::Node> elements = VectorElements(node);
    if (static_cast<int>(elements.size()) != value->size()) return false;
    T v = *value;
    for (int i = 0; i < v.size(); ++i) {
      if (!ReadScalar(elements[static_cast<size_t>(i)], &v[i])) return false;
    }
    *value = v;
    return true;
  } else {
    return ReadScalar(node, value);
  }
}

template <typename T>
std::string ValueText(const T& value) {
  if constexpr (IsEigenVector<T>::value) {
    std::string text = "[";
    for (int i = 0; i < value.size(); ++i) text += (i ? ", " : "") + ScalarText(value[i]);
    return text + "]";
  } else {
    return ScalarText(value);
  }
}

template <typename T>
nlohmann::ordered_json JsonValue(const T& value) {
  if constexpr (IsEigenVector<T>::value) {
    nlohmann::ordered_json array = nlohmann::ordered_json::array();
    for (int i = 0; i < value.size(); ++i) array.push_back(value[i]);
    return array;
  } else {
    return value;
  }
}

template <typename T>
const char* TypeName() {
  if constexpr (IsEigenVector<T>::value)
    return "a sequence of numbers of the field's length";
  else if constexpr (std::is_same_v<T, bool>)
    return "true or false";
  else if constexpr (std::is_integral_v<T>)
    return "an integer";
  else if constexpr (std::is_floating_point_v<T>)
    return "a finite number";
  else
    return "text";
}

template <typename E>
using EnumTable = std::initializer_list<std::pair<const char*, E>>;

// Walks the fields with a dotted prefix; the three visitors below derive from it.
class PrefixVisitor {
 protected:
  std::string Key(const char* name) const { return prefix_ + name; }
  template <typename Self, typename Options>
  void Descend(Self& self, const char* name, Options& group) {
    const std::string saved = prefix_;
    prefix_ += std::string(name) + ".";
    group.VisitFields(self);
    prefix_ = saved;
  }
  std::string prefix_;
};

// Applies settings to the fields they name and marks them used.
class ApplyVisitor : public PrefixVisitor {
 public:
  ApplyVisitor(const OptionSettings& settings, std::vector<bool>* used) : settings_(settings), used_(*used) {}

  template <typename T>
  void Field(const char* name, T& value, const char* /*help*/ = "") {
    ForEachMatch(name, [&](const OptionSetting& s) {
      if (!ReadValue(s.value, &value)) FailValue(s, TypeName<T>());
    });
  }
  template <typename T, typename AfterSet>
  void Field(const char* name, T& value, const char* /*help*/, AfterSet after_set) {
    ForEachMatch(name, [&](const OptionSetting& s) {
      if (!ReadValue(s.value, &value)) FailValue(s, TypeName<T>());
      if (!after_set()) FailValue(s, "a value this option accepts");
    });
  }
  template <typename E>
  void Enum(const char* name, E& value, EnumTable<E> table, const char* /*help*/ = "") {
    ForEachMatch(name, [&](const OptionSetting& s) {
      std::string text;
      if (ReadScalar(s.value, &text)) {
        for (const auto& [label, e] : table) {
          if (text == label) {
            value = e;
            return;
          }
        }
      }
      std::vector<std::string> labels;
      for (const auto& entry : table) labels.push_back(entry.first);
      FailValue(s, "one of " + JoinNames(labels));
    });
  }
  template <typename Options>
  void Group(const char* name, Options& group) {
    Descend(*this, name, group);
  }

 private:
  template <typename F>
  void ForEachMatch(const char* name, F apply) {
    const std::string key = Key(name);
    for (size_t i = 0; i < settings_.size(); ++i) {
      if (settings_[i].key != key) continue;
      apply(settings_[i]);
      used_[i] = true;
    }
  }
  const OptionSettings& settings_;
  std::vector<bool>& used_;
};

class JsonVisitor : public PrefixVisitor {
 public:
  explicit JsonVisitor(nlohmann::ordered_json* out) : out_(out) {}
  template <typename T, typename... AfterSet>
  void Field(const char* name, T& value, const char* /*help*/ = "", AfterSet&&...) {
    (*out_)[name] = JsonValue(value);
  }
  template <typename E>
  void Enum(const char* name, E& value, EnumTable<E> table, const char* /*help*/ = "") {
    for (const auto& [label, e] : table) {
      if (value == e) (*out_)[name] = label;
    }
  }
  template <typename Options>
  void Group(const char* name, Options& group) {
    nlohmann::ordered_json child = nlohmann::ordered_json::object();
    JsonVisitor visitor(&child);
    group.VisitFields(visitor);
    (*out_)[name] = std::move(child);
  }

 private:
  nlohmann::ordered_json* out_;
};

class KeysVisitor : public PrefixVisitor {
 public:
  explicit KeysVisitor(std::vector<OptionKey>* out) : out_(out) {}
  template <typename T, typename... AfterSet>
  void Field(const char* name, T& value, const char* help = "", AfterSet&&...) {
    out_->push_back({Key(name), ValueText(value), help});
  }
  template <typename E>
  void Enum(const char* name, E& value, EnumTable<E> table, const char* help = "") {
    std::string current, labels;
    for (const auto& [label, e] : table) {
      if (value == e) current = label;
      labels += (labels.empty() ? "" : ", ") + std::string(label);
    }
    out_->push_back({Key(name), current, std::string(help) + (*help ? " " : "") + "(" + labels + ")"});
  }
  template <typename Options>
  void Group(const char* name, Options& group) {
    Descend(*this, name, group);
  }

 private:
  std::vector<OptionKey>* out_;
};

}  // namespace options_detail

// Every field of `options` with its dotted key, current value and help, in listing order.
template <typename Options>
std::vector<OptionKey> OptionKeys(const Options& options) {
  Options copy = options;
  std::vector<OptionKey> keys;
  options_detail::KeysVisitor visitor(&keys);
  copy.VisitFields(visitor);
  return keys;
}

// Applies `settings` (in order: a later one overrides an earlier one for the same key).
// All or nothing: on an error `options` is left as it was.
template <typename Options>
void ApplyOptions(const OptionSettings& settings, Options* options) {
  Options copy = *options;
  std::vector<bool> used(settings.size(), false);
  options_detail::ApplyVisitor visitor(settings, &used);
  copy.VisitFields(visitor);
  for (size_t i = 0; i < settings.size(); ++i) {
    if (used[i]) continue;
    std::vector<std::string> valid;
    for (const OptionKey& k : OptionKeys(*options)) valid.push_back(k.key);
    options_detail::FailUnknown(settings[i], valid);
  }
  *options = std::move(copy);
}

// The effective options as a JSON object (groups nested, enums by name).
template <typename Options>
nlohmann::ordered_json OptionsToJson(const Options& options) {
  Options copy = options;
  nlohmann::ordered_json out = nlohmann::ordered_json::object();
  options_detail::JsonVisitor visitor(&out);
  copy.VisitFields(visitor);
  return out;
}

}  // namespace freedog

#endif  // FREEDOG_DATASETS_OPTIONS_IO_H_
