#include "quietstep/common/json.h"

#include <cmath>
#include <iomanip>
#include <sstream>

namespace quietstep {

std::string jsonNumber(double value, int significant_digits) {
  if (!std::isfinite(value)) return "null";
  std::ostringstream s;
  s << std::setprecision(significant_digits) << value;
  return s.str();
}

std::string jsonString(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    out += (c == '\n' || c == '\r') ? ' ' : c;
  }
  return out + "\"";
}

}  // namespace quietstep
