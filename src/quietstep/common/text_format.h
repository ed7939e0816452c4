#pragma once
// printf-style formatting into a std::string, for reports printed on a terminal.
#include <string>

namespace quietstep {

std::string strprintf(const char* format, ...) __attribute__((format(printf, 1, 2)));

}  // namespace quietstep
