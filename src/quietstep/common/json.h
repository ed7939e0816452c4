#pragma once
// The two pieces of JSON the summaries write by hand (summary.json of simulation runs, of the
// emulator and of `quietstep robot`): a number and a string.
#include <string>

namespace quietstep {

// A JSON number with `significant_digits`, or null for NaN and infinities (no JSON number).
std::string jsonNumber(double value, int significant_digits);
// A quoted JSON string: quotes and backslashes escaped, line breaks written as spaces.
std::string jsonString(const std::string& text);

}  // namespace quietstep
