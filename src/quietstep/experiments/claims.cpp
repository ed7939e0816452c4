#include "quietstep/experiments/claims.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "quietstep/common/config_reader.h"
#include "quietstep/common/text_format.h"

namespace quietstep::experiments {

namespace {

const std::set<std::string> kChecks = {"all", "count", "difference", "ratio"};
const std::set<std::string> kOps = {"<", "<=", ">", ">=", "=="};

Labels readLabels(const YAML::Node& node, const std::string& where) {
  Labels labels;
  if (!node) return labels;
  if (!node.IsMap()) throw ConfigError(where + " must be a mapping of axis: label");
  for (const auto& kv : node) labels[kv.first.Scalar()] = kv.second.Scalar();
  return labels;
}

LabelChoices readLabelChoices(const YAML::Node& node, const std::string& where) {
  LabelChoices choices;
  if (!node) return choices;
  if (!node.IsMap()) throw ConfigError(where + " must be a mapping of axis: label or [labels]");
  for (const auto& kv : node) {
    std::vector<std::string>& labels = choices[kv.first.Scalar()];
    if (kv.second.IsSequence()) {
      for (const YAML::Node& v : kv.second) labels.push_back(v.Scalar());
      if (labels.empty()) throw ConfigError(where + "." + kv.first.Scalar() + " must list at least one label");
    } else {
      labels.push_back(kv.second.Scalar());
    }
  }
  return choices;
}

Claim readClaim(const YAML::Node& node, const std::string& where) {
  Claim c;
  YAML::Node n = YAML::Clone(node);
  auto take = [&](const char* key) {
    YAML::Node v = n[key];
    if (v) n.remove(key);
    return v;
  };
  c.where = readLabelChoices(take("where"), where + ".where");
  c.a = readLabels(take("a"), where + ".a");
  c.b = readLabels(take("b"), where + ".b");
  c.smoke = readLabels(take("smoke"), where + ".smoke");
  const YAML::Node group = take("group_by");
  if (group) c.group_by = group.as<std::vector<std::string>>();
  ConfigReader r(n, where);
  r.read("id", c.id, {});
  r.read("source", c.source, {"paper", "goal", "guard"});
  r.read("claim", c.text, {});
  r.read("experiment", c.experiment, {});
  r.read("check", c.check, kChecks);
  r.read("metric", c.metric, {});
  r.read("op", c.op, kOps);
  r.read("threshold", c.threshold, -1e9, 1e9);
  r.read("at_least", c.at_least, 0.0, 1.0);
  r.read("status", c.status, {"met", "open"});
  r.rejectUnknownKeys();
  for (const char* key : {"id", "claim", "experiment", "check", "metric", "op", "status"})
    if (!n[key]) throw ConfigError("config: " + where + " needs '" + key + "'");
  if ((c.check == "difference" || c.check == "ratio") && (c.a.empty() || c.b.empty()))
    throw ConfigError("config: " + where + ": check " + c.check + " needs a and b");
  return c;
}

// The metric of a finished run, or NaN when it has none.
double metricOf(const ClaimRun& run, const std::string& metric) {
  if (!run.summary.IsMap() || !run.summary[metric]) return std::nan("");
  const std::string text = run.summary[metric].Scalar();
  if (text == "true") return 1.0;
  if (text == "false") return 0.0;
  if (text == "null") return -INFINITY;  // a level of no energy (dB)
  try {
    return std::stod(text);
  } catch (const std::exception&) {
    return std::nan("");
  }
}

bool compare(double value, const std::string& op, double threshold) {
  if (op == "<") return value < threshold;
  if (op == "<=") return value <= threshold;
  if (op == ">") return value > threshold;
  if (op == ">=") return value >= threshold;
  return value == threshold;
}

// Of two values, the one further from satisfying `op threshold` (for ==, the one further from the threshold).
double worse(double x, double y, const std::string& op, double threshold) {
  if (op == "<" || op == "<=") return std::max(x, y);
  if (op == ">" || op == ">=") return std::min(x, y);
  return std::abs(y - threshold) > std::abs(x - threshold) ? y : x;
}

std::string number(double v) { return std::isfinite(v) ? strprintf("%.4g", v) : (v < 0 ? "-inf" : "n/a"); }

std::string labelText(const Labels& labels) {
  std::string t;
  for (const auto& [axis, label] : labels) t += (t.empty() ? "" : ",") + axis + "=" + label;
  return t;
}

std::string labelText(const LabelChoices& choices) {
  std::string t;
  for (const auto& [axis, labels] : choices) {
    std::string any;
    for (const std::string& l : labels) any += (any.empty() ? "" : "|") + l;
    t += (t.empty() ? "" : ",") + axis + "=" + any;
  }
  return t;
}

void evaluateAll(const Claim& c, const std::vector<const ClaimRun*>& runs, ClaimResult& r) {
  bool first = true;
  r.holds = true;
  for (const ClaimRun* run : runs) {
    const double v = metricOf(*run, c.metric);
    r.holds = r.holds && compare(v, c.op, c.threshold);
    r.measured = first ? v : worse(r.measured, v, c.op, c.threshold);
    first = false;
  }
  r.measured_text = (runs.size() > 1 ? "worst " : "") + number(r.measured);
}

void evaluateCount(const Claim& c, const std::vector<const ClaimRun*>& runs, ClaimResult& r) {
  int satisfied = 0;
  for (const ClaimRun* run : runs) satisfied += compare(metricOf(*run, c.metric), c.op, c.threshold) ? 1 : 0;
  r.measured = static_cast<double>(satisfied) / static_cast<double>(runs.size());
  r.holds = r.measured >= c.at_least - 1e-12;
  r.measured_text = strprintf("%d / %zu", satisfied, runs.size());
}

void evaluatePairs(const Claim& c, const std::vector<const ClaimRun*>& runs, ClaimResult& r) {
  std::map<std::string, std::pair<const ClaimRun*, const ClaimRun*>> groups;
  for (const ClaimRun* run : runs) {
    Labels key;
    for (const std::string& axis : c.group_by) key[axis] = run->labels.count(axis) ? run->labels.at(axis) : "";
    auto& g = groups[labelText(key)];
    if (labelsMatch(run->labels, c.a)) g.first = run;
    if (labelsMatch(run->labels, c.b)) g.second = run;
  }
  bool first = true;
  r.holds = !groups.empty();
  std::string worst_group;
  for (const auto& [key, pair] : groups) {
    if (pair.first == nullptr || pair.second == nullptr) {
      r.problem = "no a/b pair in group " + key;
      r.holds = false;
      return;
    }
    const double va = metricOf(*pair.first, c.metric), vb = metricOf(*pair.second, c.metric);
    const double v = c.check == "ratio" ? va / vb : va - vb;
    r.holds = r.holds && compare(v, c.op, c.threshold);
    const double w = first ? v : worse(r.measured, v, c.op, c.threshold);
    if (first || w != r.measured) worst_group = key;
    r.measured = w;
    first = false;
  }
  r.measured_text = (groups.size() > 1 ? "worst " : "") + number(r.measured) +
                    (worst_group.empty() ? "" : " (" + worst_group + ")");
}

}  // namespace

bool labelsMatch(const Labels& run, const Labels& wanted) {
  for (const auto& [axis, label] : wanted) {
    const auto it = run.find(axis);
    if (it == run.end() || it->second != label) return false;
  }
  return true;
}

bool labelsMatch(const Labels& run, const LabelChoices& wanted) {
  for (const auto& [axis, labels] : wanted) {
    const auto it = run.find(axis);
    if (it == run.end() || std::find(labels.begin(), labels.end(), it->second) == labels.end()) return false;
  }
  return true;
}

std::vector<Claim> loadClaims(const std::string& path) {
  const YAML::Node root = loadYamlFile(path);
  if (!root.IsMap() || !root["claims"] || !root["claims"].IsSequence())
    throw ConfigError("claims " + path + ": expected a mapping with a list 'claims'");
  std::vector<Claim> claims;
  std::set<std::string> ids;
  for (size_t i = 0; i < root["claims"].size(); ++i) {
    const std::string where = "claims[" + std::to_string(i) + "]";
    try {
      claims.push_back(readClaim(root["claims"][i], where));
    } catch (const ConfigError& e) {
      throw ConfigError("claims " + path + ": " + e.what());
    }
    if (!ids.insert(claims.back().id).second)
      throw ConfigError("claims " + path + ": " + where + ": the id '" + claims.back().id + "' is used twice");
  }
  return claims;
}

ClaimResult evaluateClaim(const Claim& c, const std::vector<ClaimRun>& runs) {
  ClaimResult r;
  r.threshold_text = (c.check == "count" ? "share with " : "") + c.metric + " " + c.op + " " + number(c.threshold) +
                     (c.check == "count" ? strprintf(" >= %.0f %%", 100.0 * c.at_least) : "");
  if (c.check == "difference" || c.check == "ratio")
    r.threshold_text = c.metric + ": " + labelText(c.a) + (c.check == "ratio" ? " / " : " - ") + labelText(c.b) + " " +
                       c.op + " " + number(c.threshold);
  std::vector<const ClaimRun*> selected;
  for (const ClaimRun& run : runs)
    if (labelsMatch(run.labels, c.where)) selected.push_back(&run);
  r.runs = static_cast<int>(selected.size());
  for (const ClaimRun* run : selected)
    if (!run->summary.IsMap()) r.problem = "run " + labelText(run->labels) + " has no result";
  if (selected.empty()) r.problem = "no run of " + c.experiment + " matches " + labelText(c.where);
  if (!r.problem.empty()) {
    r.measured_text = "n/a";
    return r;
  }
  if (c.check == "all") evaluateAll(c, selected, r);
  if (c.check == "count") evaluateCount(c, selected, r);
  if (c.check == "difference" || c.check == "ratio") evaluatePairs(c, selected, r);
  return r;
}

std::string verdict(const Claim& c, const ClaimResult& r) {
  if (c.status == "met") return r.holds ? "met" : "FAILED";
  return r.holds ? "open: now holds" : "open";
}

bool isRegression(const Claim& c, const ClaimResult& r) { return c.status == "met" && !r.holds; }

}  // namespace quietstep::experiments
