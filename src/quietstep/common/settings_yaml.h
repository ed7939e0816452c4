#pragma once
// Reading described settings (common/settings.h) from YAML: each field through ConfigReader
// (range, type, the full dotted key in every error), unknown keys rejected in every mapping.
// A key that is absent keeps its value, so a profile overrides only what it names.
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "quietstep/common/config_reader.h"
#include "quietstep/common/settings.h"

namespace quietstep {

class YamlSettingsReader final : public SettingsVisitor {
 public:
  // `root` is the mapping the described struct reads from; `path` its dotted key ("" at the root).
  YamlSettingsReader(const YAML::Node& root, const std::string& path);
  void field(const char* key, double& value, Range range, const char* doc) override;
  void field(const char* key, int& value, IntRange range, const char* doc) override;
  void field(const char* key, bool& value, const char* doc) override;
  void field(const char* key, std::string& value, Choices choices, const char* doc) override;
  void field(const char* key, Vec3& value, Range range, const char* doc) override;
  void beginGroup(const char* key, const char* doc) override;
  void endGroup() override;
  // Rejects keys of the root mapping that no field read.
  void finish();

 private:
  std::vector<ConfigReader> readers_;  // the root, then one per open group
};

// Reads `node` onto `settings` (the values it does not name stay); throws ConfigError.
template <class Settings>
void readSettings(const YAML::Node& node, Settings& settings, const std::string& path = "") {
  YamlSettingsReader reader(node, path);
  describe(reader, settings);
  reader.finish();
}

}  // namespace quietstep
