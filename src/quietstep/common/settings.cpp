#include "quietstep/common/settings.h"

#include <charconv>
#include <cmath>
#include <sstream>

#include "quietstep/common/settings_yaml.h"

namespace quietstep {

namespace {

constexpr std::size_t kCommentColumn = 40;  // echo: comments start here (or two spaces after the value)

// The shortest decimal text that reads back as exactly `value`.
std::string shortest(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

std::string vectorText(const Vec3& v) {
  return "[" + shortest(v[0]) + ", " + shortest(v[1]) + ", " + shortest(v[2]) + "]";
}

std::string rangeText(double min, double max) { return "[" + shortest(min) + ", " + shortest(max) + "]"; }

std::string choicesText(Choices choices) {
  std::string text;
  for (const char* c : choices) text += (text.empty() ? "" : " | ") + std::string(c);
  return text;
}

// The doc with the allowed values appended: "s, the swing time [0.05, 1]".
std::string comment(const char* doc, const std::string& allowed) {
  const std::string d = doc == nullptr ? "" : doc;
  if (allowed.empty()) return d;
  return d.empty() ? allowed : d + " " + allowed;
}

}  // namespace

// ---- echo

void SettingsEcho::line(const std::string& entry, const std::string& note) {
  std::string text = std::string(2 * depth_, ' ') + entry;
  if (!note.empty()) {
    text += std::string(text.size() + 2 < kCommentColumn ? kCommentColumn - text.size() : 2, ' ');
    text += "# " + note;
  }
  text_ += text + "\n";
}

void SettingsEcho::field(const char* key, double& value, Range range, const char* doc) {
  line(std::string(key) + ": " + shortest(value), comment(doc, rangeText(range.min, range.max)));
}
void SettingsEcho::field(const char* key, int& value, IntRange range, const char* doc) {
  line(std::string(key) + ": " + std::to_string(value),
       comment(doc, "[" + std::to_string(range.min) + ", " + std::to_string(range.max) + "]"));
}
void SettingsEcho::field(const char* key, bool& value, const char* doc) {
  line(std::string(key) + ": " + (value ? "true" : "false"), comment(doc, ""));
}
void SettingsEcho::field(const char* key, std::string& value, Choices choices, const char* doc) {
  line(std::string(key) + ": " + value, comment(doc, choices.size() > 0 ? "(" + choicesText(choices) + ")" : ""));
}
void SettingsEcho::field(const char* key, Vec3& value, Range range, const char* doc) {
  line(std::string(key) + ": " + vectorText(value), comment(doc, rangeText(range.min, range.max) + " each"));
}
void SettingsEcho::beginGroup(const char* key, const char* doc) {
  line(std::string(key) + ":", comment(doc, ""));
  ++depth_;
}
void SettingsEcho::endGroup() { --depth_; }

// ---- range check

std::string SettingsRangeCheck::fullKey(const char* key) const {
  std::string k;
  for (const std::string& p : path_)
    if (!p.empty()) k += p + ".";
  return k + key;
}

void SettingsRangeCheck::field(const char* key, double& value, Range range, const char* /*doc*/) {
  if (std::isfinite(value) && value >= range.min && value <= range.max) return;
  throw ConfigError("config: " + fullKey(key) + " = " + shortest(value) + " is out of range " +
                    rangeText(range.min, range.max));
}
void SettingsRangeCheck::field(const char* key, int& value, IntRange range, const char* /*doc*/) {
  if (value >= range.min && value <= range.max) return;
  throw ConfigError("config: " + fullKey(key) + " = " + std::to_string(value) + " is out of range [" +
                    std::to_string(range.min) + ", " + std::to_string(range.max) + "]");
}
void SettingsRangeCheck::field(const char* /*key*/, bool& /*value*/, const char* /*doc*/) {}
void SettingsRangeCheck::field(const char* key, std::string& value, Choices choices, const char* /*doc*/) {
  if (choices.size() == 0) return;
  for (const char* c : choices)
    if (value == c) return;
  throw ConfigError("config: " + fullKey(key) + " = '" + value + "' is not one of {" + choicesText(choices) + "}");
}
void SettingsRangeCheck::field(const char* key, Vec3& value, Range range, const char* /*doc*/) {
  for (int i = 0; i < 3; ++i) {
    if (std::isfinite(value[i]) && value[i] >= range.min && value[i] <= range.max) continue;
    throw ConfigError("config: " + fullKey(key) + "[" + std::to_string(i) + "] = " + shortest(value[i]) +
                      " is out of range " + rangeText(range.min, range.max));
  }
}
void SettingsRangeCheck::beginGroup(const char* key, const char* /*doc*/) { path_.emplace_back(key); }
void SettingsRangeCheck::endGroup() { path_.pop_back(); }

// ---- YAML

YamlSettingsReader::YamlSettingsReader(const YAML::Node& root, const std::string& path) {
  readers_.emplace_back(root, path);
}

void YamlSettingsReader::field(const char* key, double& value, Range range, const char* /*doc*/) {
  readers_.back().read(key, value, range.min, range.max);
}
void YamlSettingsReader::field(const char* key, int& value, IntRange range, const char* /*doc*/) {
  readers_.back().read(key, value, range.min, range.max);
}
void YamlSettingsReader::field(const char* key, bool& value, const char* /*doc*/) { readers_.back().read(key, value); }
void YamlSettingsReader::field(const char* key, std::string& value, Choices choices, const char* /*doc*/) {
  const std::set<std::string> allowed(choices.begin(), choices.end());
  readers_.back().read(key, value, allowed);
}
void YamlSettingsReader::field(const char* key, Vec3& value, Range range, const char* /*doc*/) {
  readers_.back().read(key, value, range.min, range.max);
}
void YamlSettingsReader::beginGroup(const char* key, const char* /*doc*/) {
  ConfigReader child = readers_.back().child(key);
  readers_.push_back(std::move(child));
}
void YamlSettingsReader::endGroup() {
  readers_.back().rejectUnknownKeys();
  readers_.pop_back();
}
void YamlSettingsReader::finish() { readers_.front().rejectUnknownKeys(); }

}  // namespace quietstep
