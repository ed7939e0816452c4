#pragma once
// One description per settings struct serves reading it, checking it and printing it.
//
// Each library owns its settings structs (the way each OCS2 module owns its Settings) and
// describes every one of them once, next to its definition:
//
//   void describe(SettingsVisitor& v, SwingSettings& s) {
//     v.field("apex_height", s.apex_height, {0.01, 0.25}, "m above the higher of lift-off and touchdown");
//     v.field("lift_fraction", s.lift_fraction, {0.1, 0.9}, "share of the swing time rising");
//   }
//
// A nested struct is described by its own describe() inside group(v, "key", nested, "doc"). The
// visitors then do the rest: readSettings (common/settings_yaml.h) reads a YAML mapping onto the
// struct (ranges checked, unknown keys rejected, every error naming the full dotted key),
// checkSettings checks a struct built in code against the same ranges, and echoSettings prints it
// as YAML with the docs and ranges as comments (a valid profile: reading it back gives the same
// values). Adding a tuning key is one field in the struct and one line in its describe().
//
// This header is light (no yaml-cpp): library headers declare their describe() with it.
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <vector>

#include "quietstep/common/types.h"

namespace quietstep {

// A problem with configuration: always names the key (or the file) and what is wrong.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Range {  // closed interval of a real-valued setting (and of each entry of a vector)
  double min, max;
};
struct IntRange {
  int min, max;
};
// Allowed values of a text setting (empty: any text).
using Choices = std::initializer_list<const char*>;

class SettingsVisitor {
 public:
  virtual ~SettingsVisitor() = default;
  // `doc`: unit and meaning, e.g. "s, the time a foot is in the air".
  virtual void field(const char* key, double& value, Range range, const char* doc) = 0;
  virtual void field(const char* key, int& value, IntRange range, const char* doc) = 0;
  virtual void field(const char* key, bool& value, const char* doc) = 0;
  virtual void field(const char* key, std::string& value, Choices choices, const char* doc) = 0;
  virtual void field(const char* key, Vec3& value, Range range, const char* doc) = 0;
  // A nested mapping; group() below calls these around the nested struct's describe().
  virtual void beginGroup(const char* key, const char* doc) = 0;
  virtual void endGroup() = 0;
};

template <class Settings>
void group(SettingsVisitor& v, const char* key, Settings& settings, const char* doc) {
  v.beginGroup(key, doc);
  describe(v, settings);
  v.endGroup();
}

// Prints settings as YAML: `key: value  # doc [range]`, nested groups indented by two spaces.
// Numbers are written in their shortest form that reads back exactly.
class SettingsEcho final : public SettingsVisitor {
 public:
  void field(const char* key, double& value, Range range, const char* doc) override;
  void field(const char* key, int& value, IntRange range, const char* doc) override;
  void field(const char* key, bool& value, const char* doc) override;
  void field(const char* key, std::string& value, Choices choices, const char* doc) override;
  void field(const char* key, Vec3& value, Range range, const char* doc) override;
  void beginGroup(const char* key, const char* doc) override;
  void endGroup() override;
  const std::string& text() const { return text_; }

 private:
  void line(const std::string& entry, const std::string& comment);
  std::string text_;
  int depth_ = 0;
};

// Checks every value against its range (and text against its choices); throws ConfigError
// naming the first bad key, e.g. "config: mpc.horizon = 0 is out of range [1, 100]".
class SettingsRangeCheck final : public SettingsVisitor {
 public:
  explicit SettingsRangeCheck(std::string prefix) : path_{std::move(prefix)} {}
  void field(const char* key, double& value, Range range, const char* doc) override;
  void field(const char* key, int& value, IntRange range, const char* doc) override;
  void field(const char* key, bool& value, const char* doc) override;
  void field(const char* key, std::string& value, Choices choices, const char* doc) override;
  void field(const char* key, Vec3& value, Range range, const char* doc) override;
  void beginGroup(const char* key, const char* doc) override;
  void endGroup() override;

 private:
  std::string fullKey(const char* key) const;
  std::vector<std::string> path_;
};

// The visitors only read through the reference describe() takes (describe() serves reading too,
// hence non-const), so a const struct is never written.
template <class Settings>
std::string echoSettings(const Settings& settings) {
  SettingsEcho echo;
  describe(echo, const_cast<Settings&>(settings));
  return echo.text();
}

// `prefix`: the key path of `settings` in messages ("" at the root).
template <class Settings>
void checkSettings(const Settings& settings, const std::string& prefix = "") {
  SettingsRangeCheck check(prefix);
  describe(check, const_cast<Settings&>(settings));
}

}  // namespace quietstep
