#include "quietstep/common/config_reader.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace quietstep {

namespace {
std::string rangeText(double min, double max) {
  std::ostringstream s;
  s << "[" << min << ", " << max << "]";
  return s.str();
}
}  // namespace

ConfigReader::ConfigReader(YAML::Node node, std::string path) : node_(std::move(node)), path_(std::move(path)) {
  if (node_ && !node_.IsNull() && !node_.IsMap()) {
    throw ConfigError("config: '" + (path_.empty() ? std::string("<root>") : path_) + "' must be a mapping");
  }
}

std::string ConfigReader::fullKey(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

bool ConfigReader::has(const std::string& key) const { return node_ && node_.IsMap() && node_[key]; }

YAML::Node ConfigReader::scalarNode(const std::string& key) {
  used_.insert(key);
  YAML::Node n = node_[key];
  if (!n.IsScalar()) throw ConfigError("config: " + fullKey(key) + " must be a single value");
  return n;
}

void ConfigReader::read(const std::string& key, double& value, double min, double max) {
  if (!has(key)) return;
  const YAML::Node n = scalarNode(key);
  double v = 0.0;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    throw ConfigError("config: " + fullKey(key) + " = '" + n.Scalar() + "' is not a number");
  }
  if (!std::isfinite(v) || v < min || v > max) {
    std::ostringstream s;
    s << "config: " << fullKey(key) << " = " << v << " is out of range " << rangeText(min, max);
    throw ConfigError(s.str());
  }
  value = v;
}

void ConfigReader::read(const std::string& key, int& value, int min, int max) {
  if (!has(key)) return;
  const YAML::Node n = scalarNode(key);
  int v = 0;
  try {
    v = n.as<int>();
  } catch (const YAML::Exception&) {
    throw ConfigError("config: " + fullKey(key) + " = '" + n.Scalar() + "' is not an integer");
  }
  if (v < min || v > max) {
    std::ostringstream s;
    s << "config: " << fullKey(key) << " = " << v << " is out of range " << rangeText(min, max);
    throw ConfigError(s.str());
  }
  value = v;
}

void ConfigReader::read(const std::string& key, bool& value) {
  if (!has(key)) return;
  const YAML::Node n = scalarNode(key);
  try {
    value = n.as<bool>();
  } catch (const YAML::Exception&) {
    throw ConfigError("config: " + fullKey(key) + " = '" + n.Scalar() + "' is not true/false");
  }
}

void ConfigReader::read(const std::string& key, std::string& value, const std::set<std::string>& allowed) {
  if (!has(key)) return;
  const std::string v = scalarNode(key).Scalar();
  if (!allowed.empty() && allowed.count(v) == 0) {
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    throw ConfigError("config: " + fullKey(key) + " = '" + v + "' is not one of {" + list + "}");
  }
  value = v;
}

template <int N>
void ConfigReader::readVector(const std::string& key, Eigen::Matrix<double, N, 1>& value, double min, double max) {
  if (!has(key)) return;
  used_.insert(key);
  const YAML::Node n = node_[key];
  if (!n.IsSequence() || static_cast<int>(n.size()) != N) {
    throw ConfigError("config: " + fullKey(key) + " must be a list of " + std::to_string(N) + " numbers");
  }
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) {
    try {
      v[i] = n[i].as<double>();
    } catch (const YAML::Exception&) {
      throw ConfigError("config: " + fullKey(key) + "[" + std::to_string(i) + "] is not a number");
    }
    if (!std::isfinite(v[i]) || v[i] < min || v[i] > max) {
      std::ostringstream s;
      s << "config: " << fullKey(key) << "[" << i << "] = " << v[i] << " is out of range " << rangeText(min, max);
      throw ConfigError(s.str());
    }
  }
  value = v;
}

void ConfigReader::read(const std::string& key, Vec3& value, double min, double max) {
  readVector<3>(key, value, min, max);
}
void ConfigReader::read(const std::string& key, Vec4& value, double min, double max) {
  readVector<4>(key, value, min, max);
}

ConfigReader ConfigReader::child(const std::string& key) {
  used_.insert(key);
  if (!has(key)) return ConfigReader(YAML::Node(), fullKey(key));
  return ConfigReader(node_[key], fullKey(key));
}

void ConfigReader::rejectUnknownKeys() const {
  if (!node_ || !node_.IsMap()) return;
  for (const auto& kv : node_) {
    const std::string k = kv.first.as<std::string>();
    if (used_.count(k) == 0) throw ConfigError("config: unknown key '" + fullKey(k) + "'");
  }
}

namespace {

constexpr std::uintmax_t kMaxConfigBytes = 1 << 20;  // a configuration is a page or two of YAML

// yaml-cpp keeps the first of two equal keys without a word: a second `mpc:` block would be
// ignored. Every mapping of the document is checked; `path` names the mapping in messages.
void rejectDuplicateKeys(const YAML::Node& node, const std::string& path, const std::string& filename) {
  if (node.IsMap()) {
    std::set<std::string> seen;
    for (const auto& kv : node) {
      const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : "<non-scalar key>";
      const std::string full = path.empty() ? key : path + "." + key;
      if (!seen.insert(key).second) throw ConfigError("config: '" + filename + "' has the key '" + full + "' twice");
      rejectDuplicateKeys(kv.second, full, filename);
    }
  } else if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i)
      rejectDuplicateKeys(node[i], path + "[" + std::to_string(i) + "]", filename);
  }
}

}  // namespace

YAML::Node loadYamlFile(const std::string& filename) {
  std::error_code error;
  if (std::filesystem::is_directory(filename, error))
    throw ConfigError("config: '" + filename + "' is a directory, not a YAML file");
  const std::uintmax_t bytes = std::filesystem::file_size(filename, error);
  if (!error && bytes > kMaxConfigBytes)
    throw ConfigError("config: '" + filename + "' is " + std::to_string(bytes) +
                      " bytes; a configuration file is at most 1 MiB");
  std::ifstream in(filename);
  if (!in) throw ConfigError("config: cannot open file '" + filename + "'");
  YAML::Node root;
  try {
    root = YAML::Load(in);
  } catch (const YAML::Exception& e) {
    throw ConfigError("config: '" + filename + "' is not valid YAML: " + e.what());
  }
  if (!root || root.IsNull()) throw ConfigError("config: '" + filename + "' is empty (no keys)");
  rejectDuplicateKeys(root, "", filename);
  return root;
}

}  // namespace quietstep
