#pragma once
// Typed, validated reading of YAML configuration. Every error names the full
// key path and the allowed range, e.g. "config: mpc.horizon = 0 is out of range [1, 100]".
// Unknown keys are errors too (a typo must not silently fall back to a default).
#include <yaml-cpp/yaml.h>

#include <set>
#include <stdexcept>
#include <string>

#include "quietstep/common/settings.h"
#include "quietstep/common/types.h"

namespace quietstep {

class ConfigReader {
 public:
  // `path` is the dotted prefix used in messages ("" for the root).
  ConfigReader(YAML::Node node, std::string path);

  // Each read leaves `value` untouched when the key is absent (the default stays).
  void read(const std::string& key, double& value, double min, double max);
  void read(const std::string& key, int& value, int min, int max);
  void read(const std::string& key, bool& value);
  void read(const std::string& key, std::string& value, const std::set<std::string>& allowed);
  void read(const std::string& key, Vec3& value, double min, double max);
  void read(const std::string& key, Vec4& value, double min, double max);

  bool has(const std::string& key) const;
  // A nested mapping (empty reader when absent).
  ConfigReader child(const std::string& key);
  // Throws on keys that were never read.
  void rejectUnknownKeys() const;

 private:
  std::string fullKey(const std::string& key) const;
  YAML::Node scalarNode(const std::string& key);
  template <int N>
  void readVector(const std::string& key, Eigen::Matrix<double, N, 1>& value, double min, double max);

  YAML::Node node_;
  std::string path_;
  std::set<std::string> used_;
};

// Loads a YAML file; throws ConfigError naming the file when it is missing, a directory, over 1 MiB,
// empty, not valid YAML, or has a key twice in one mapping (naming the key).
YAML::Node loadYamlFile(const std::string& filename);

}  // namespace quietstep
