#include "datasets/options_io.h"

#include <cmath>
#include <limits>

#include "datasets/number_format.h"
#include "datasets/yaml_fields.h"

namespace freedog {
namespace {

std::string Where(const std::string& file, const YAML::Node& node) {
  const int line = YamlLine(node);
  return line > 0 ? file + ":" + std::to_string(line) : file;
}

void Flatten(const YAML::Node& map, const std::string& prefix, const std::string& file, OptionSettings* out) {
  for (const auto& entry : map) {
    const std::string key = prefix + entry.first.as<std::string>();
    if (entry.second.IsMap()) {
      Flatten(entry.second, key + ".", file, out);
    } else {
      out->push_back({key, entry.second, Where(file, entry.first)});
    }
  }
}

}  // namespace

OptionSettings SettingsFromYaml(const YAML::Node& map, const std::string& file) {
  OptionSettings settings;
  if (!map || map.IsNull()) return settings;
  if (!map.IsMap()) throw OptionsError(Where(file, map) + ": expected a map of option keys");
  Flatten(map, "", file, &settings);
  return settings;
}

OptionSettings SettingsFromYamlFile(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw OptionsError(path + ": cannot open the options file");
  } catch (const YAML::Exception& e) {
    throw OptionsError(path + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  return SettingsFromYaml(root, path);
}

OptionSetting SettingFromText(const std::string& key_value, const std::string& source) {
  const std::string where = source.empty() ? key_value : source;
  const size_t eq = key_value.find('=');
  if (eq == std::string::npos || eq == 0) throw OptionsError(where + ": expected key=value");
  OptionSetting setting{key_value.substr(0, eq), YAML::Node(), where};
  const std::string text = key_value.substr(eq + 1);
  try {
    setting.value = YAML::Load(text);
  } catch (const YAML::Exception&) {
    setting.value = YAML::Node(text);  // not YAML: plain text
  }
  if (setting.value.IsMap()) setting.value = YAML::Node(text);
  return setting;
}

OptionSettings SettingsUnder(const OptionSettings& settings, const std::string& prefix) {
  OptionSettings out;
  const std::string head = prefix + ".";
  for (const OptionSetting& s : settings) {
    if (s.key.compare(0, head.size(), head) == 0)
      out.push_back({s.key.substr(head.size()), s.value, s.source});
  }
  return out;
}

namespace options_detail {

bool ReadScalar(const YAML::Node& node, std::string* v) {
  if (!node.IsScalar()) return false;
  *v = node.Scalar();
  return true;
}

bool ReadScalar(const YAML::Node& node, double* v) {
  std::string text;
  return ReadScalar(node, &text) && ParseFiniteDouble(text, v);
}

bool ReadScalar(const YAML::Node& node, float* v) {
  double d = 0.0;
  if (!ReadScalar(node, &d) || std::abs(d) > std::numeric_limits<float>::max()) return false;
  *v = static_cast<float>(d);
  return true;
}

bool ReadScalar(const YAML::Node& node, int64_t* v) {
  std::string text;
  return ReadScalar(node, &text) && ParseInt64(text, v);
}

bool ReadScalar(const YAML::Node& node, int* v) {
  int64_t i = 0;
  if (!ReadScalar(node, &i) || i < std::numeric_limits<int>::min() || i > std::numeric_limits<int>::max())
    return false;
  *v = static_cast<int>(i);
  return true;
}

bool ReadScalar(const YAML::Node& node, size_t* v) {
  int64_t i = 0;
  if (!ReadScalar(node, &i) || i < 0) return false;
  *v = static_cast<size_t>(i);
  return true;
}

bool ReadScalar(const YAML::Node& node, bool* v) {
  std::string text;
  if (!ReadScalar(node, &text)) return false;
  if (text == "true" || text == "1" || text == "yes" || text == "on") {
    *v = true;
    return true;
  }
  if (text == "false" || text == "0" || text == "no" || text == "off") {
    *v = false;
    return true;
  }
  return false;
}

std::string ScalarText(double v) { return FormatDouble(v); }

std::vector<YAML::Node> VectorElements(const YAML::Node& node) {
  std::vector<YAML::Node> elements;
  if (node.IsSequence()) {
    for (const YAML::Node& e : node) elements.push_back(e);
  } else if (node.IsScalar()) {
    const std::string& text = node.Scalar();
    size_t start = 0;
    while (true) {
      const size_t comma = text.find(',', start);
      elements.emplace_back(
          text.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
  }
  return elements;
}

std::string JoinNames(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

void FailValue(const OptionSetting& setting, const std::string& expected) {
  std::string text = setting.value.IsScalar() ? setting.value.Scalar() : "(not a scalar)";
  throw OptionsError(setting.source + ": option '" + setting.key + "': cannot read '" + text + "' as " +
                     expected);
}

void FailUnknown(const OptionSetting& setting, const std::vector<std::string>& valid) {
  // List the keys of the group the setting aimed at when it names one, else all of them.
  std::vector<std::string> shown;
  const size_t dot = setting.key.rfind('.');
  if (dot != std::string::npos) {
    const std::string group = setting.key.substr(0, dot + 1);
    for (const std::string& k : valid) {
      if (k.compare(0, group.size(), group) == 0) shown.push_back(k);
    }
  }
  if (shown.empty()) shown = valid;
  throw OptionsError(setting.source + ": unknown option '" + setting.key + "' (valid: " + JoinNames(shown) +
                     ")");
}

}  // namespace options_detail
}  // namespace freedog
