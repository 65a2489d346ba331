#include "datasets/options_io.h"

#include <cstdio>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

namespace freedog {
namespace {

struct InnerOptions {
  double gain = 1.5;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();

  template <typename Visitor>
  void VisitFields(Visitor& v) {
    v.Field("gain", gain, "a gain");
    v.Field("axis", axis, "a direction");
  }
};

struct OuterOptions {
  enum class Mode { kFast, kExact };
  int count = 3;
  bool enabled = false;
  std::string name = "default";
  Mode mode = Mode::kFast;
  InnerOptions inner;

  template <typename Visitor>
  void VisitFields(Visitor& v) {
    v.Field("count", count, "how many");
    v.Field("enabled", enabled);
    v.Field("name", name);
    v.Enum("mode", mode, {{"fast", Mode::kFast}, {"exact", Mode::kExact}}, "which mode");
    v.Group("inner", inner);
  }
};

OptionSettings Settings(std::initializer_list<const char*> texts) {
  OptionSettings settings;
  for (const char* t : texts) settings.push_back(SettingFromText(t));
  return settings;
}

std::string ErrorOf(const OptionSettings& settings) {
  OuterOptions options;
  try {
    ApplyOptions(settings, &options);
  } catch (const OptionsError& e) {
    return e.what();
  }
  return "";
}

TEST(OptionsIo, SetsEveryFieldTypeFromText) {
  OuterOptions o;
  ApplyOptions(Settings({"count=7", "enabled=true", "name=abc", "mode=exact", "inner.gain=0.25",
                         "inner.axis=[1, 0, 0]"}),
               &o);
  EXPECT_EQ(o.count, 7);
  EXPECT_TRUE(o.enabled);
  EXPECT_EQ(o.name, "abc");
  EXPECT_EQ(o.mode, OuterOptions::Mode::kExact);
  EXPECT_EQ(o.inner.gain, 0.25);  // exact: 0.25 is a binary fraction
  EXPECT_EQ(o.inner.axis, Eigen::Vector3d::UnitX());
  // A vector also reads from "x,y,z" text, as a shell user types it.
  ApplyOptions(Settings({"inner.axis=0,1,0"}), &o);
  EXPECT_EQ(o.inner.axis, Eigen::Vector3d::UnitY());
}

TEST(OptionsIo, NestedAndDottedYamlAgreeAndLaterSettingsWin) {
  const YAML::Node nested = YAML::Load("count: 4\ninner:\n  gain: 2.0\n");
  const YAML::Node dotted = YAML::Load("count: 4\ninner.gain: 2.0\n");
  OuterOptions a, b;
  ApplyOptions(SettingsFromYaml(nested, "a.yaml"), &a);
  ApplyOptions(SettingsFromYaml(dotted, "b.yaml"), &b);
  EXPECT_EQ(a.count, 4);
  EXPECT_EQ(a.inner.gain, 2.0);
  EXPECT_EQ(OptionsToJson(a), OptionsToJson(b));
  // A config file, then the command line: the command line wins.
  OptionSettings settings = SettingsFromYaml(nested, "a.yaml");
  settings.push_back(SettingFromText("count=9"));
  ApplyOptions(settings, &a);
  EXPECT_EQ(a.count, 9);
}

TEST(OptionsIo, UnknownKeyNamesItsSourceAndTheValidKeysOfItsGroup) {
  const std::string error =
      ErrorOf(SettingsFromYaml(YAML::Load("count: 1\ninner:\n  gian: 2\n"), "run.yaml"));
  EXPECT_NE(error.find("run.yaml:3"), std::string::npos) << error;  // the line of the bad key
  EXPECT_NE(error.find("'inner.gian'"), std::string::npos) << error;
  EXPECT_NE(error.find("inner.gain, inner.axis"), std::string::npos) << error;
  EXPECT_EQ(error.find("count,"), std::string::npos) << "lists only the group's keys: " << error;
  // A top-level key lists every key.
  const std::string top = ErrorOf({SettingFromText("cuont=1", "--set cuont=1")});
  EXPECT_NE(top.find("--set cuont=1: unknown option 'cuont'"), std::string::npos) << top;
  EXPECT_NE(top.find("count, enabled, name, mode, inner.gain, inner.axis"), std::string::npos) << top;
}

TEST(OptionsIo, BadValuesAreRejectedWithTheExpectedForm) {
  EXPECT_NE(ErrorOf(Settings({"count=1.5"})).find("as an integer"), std::string::npos);
  EXPECT_NE(ErrorOf(Settings({"count=3x"})).find("as an integer"), std::string::npos);
  EXPECT_NE(ErrorOf(Settings({"enabled=maybe"})).find("true or false"), std::string::npos);
  EXPECT_NE(ErrorOf(Settings({"inner.gain=nan"})).find("a finite number"), std::string::npos);
  EXPECT_NE(ErrorOf(Settings({"inner.axis=[1, 2]"})).find("sequence"), std::string::npos);
  const std::string e = ErrorOf(Settings({"mode=slow"}));
  EXPECT_NE(e.find("one of fast, exact"), std::string::npos) << e;
  EXPECT_THROW(SettingFromText("no_equals_sign"), OptionsError);
}

TEST(OptionsIo, AllOrNothing) {
  OuterOptions o;
  EXPECT_THROW(ApplyOptions(Settings({"count=8", "unknown=1"}), &o), OptionsError);
  EXPECT_EQ(o.count, 3) << "a failed apply must leave the options as they were";
}

TEST(OptionsIo, RecordListsEveryFieldAndReadsBack) {
  OuterOptions o;
  o.mode = OuterOptions::Mode::kExact;
  o.inner.gain = 0.1;  // not a binary fraction: the record must keep every bit
  const nlohmann::ordered_json record = OptionsToJson(o);
  EXPECT_EQ(record["mode"], "exact");
  EXPECT_EQ(record["inner"]["axis"], nlohmann::ordered_json::array({0.0, 0.0, 1.0}));
  // The record, written as YAML, sets a default-constructed struct back to the same options.
  OuterOptions back;
  ApplyOptions(SettingsFromYaml(YAML::Load(record.dump()), "record"), &back);
  EXPECT_EQ(OptionsToJson(back), record);
  EXPECT_EQ(back.inner.gain, 0.1);
  const std::vector<OptionKey> keys = OptionKeys(o);
  ASSERT_EQ(keys.size(), 6u);
  EXPECT_EQ(keys[3].key, "mode");
  EXPECT_EQ(keys[3].value, "exact");
  EXPECT_NE(keys[3].help.find("(fast, exact)"), std::string::npos);
  EXPECT_EQ(keys[5].key, "inner.axis");
}

TEST(OptionsIo, FileErrorsNameTheFile) {
  EXPECT_THROW(SettingsFromYamlFile("/nonexistent/options.yaml"), OptionsError);
  const std::string path = testing::TempDir() + "/bad_options.yaml";
  std::ofstream(path) << "count: [1, 2\n";
  try {
    SettingsFromYamlFile(path);
    FAIL() << "a syntax error must throw";
  } catch (const OptionsError& e) {
    EXPECT_NE(std::string(e.what()).find(path + ":"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
  EXPECT_THROW(SettingsFromYaml(YAML::Load("[1, 2]"), "list.yaml"), OptionsError);
}

TEST(OptionsIo, SettingsUnderStripsThePrefix) {
  const OptionSettings all = Settings({"estimator.a.x=1", "estimator.ab.y=2", "scenario.z=3"});
  const OptionSettings a = SettingsUnder(all, "estimator.a");
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].key, "x");
}

}  // namespace
}  // namespace freedog
