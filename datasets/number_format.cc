#include "datasets/number_format.h"

#include <charconv>
#include <cmath>

namespace freedog {

std::string FormatDouble(double value) {
  // std::to_chars without a precision writes the shortest text that reads back to the
  // same double (never more than max_digits10 = 17 significant digits): exact round trip,
  // and 0.05 stays "0.05" rather than "0.050000000000000003".
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

bool ParseDouble(std::string_view text, double* value) {
  if (text.empty()) return false;
  const char* begin = text.data();
  const char* end = begin + text.size();
  // from_chars does not accept a leading '+'; files written by other tools may have one.
  if (*begin == '+') ++begin;
  const auto result = std::from_chars(begin, end, *value, std::chars_format::general);
  return result.ec == std::errc() && result.ptr == end;
}

bool ParseFiniteDouble(std::string_view text, double* value) {
  return ParseDouble(text, value) && std::isfinite(*value);
}

bool ParseInt64(std::string_view text, int64_t* value) {
  if (text.empty()) return false;
  const char* end = text.data() + text.size();
  const auto result = std::from_chars(text.data(), end, *value);
  return result.ec == std::errc() && result.ptr == end;
}

bool ParseUint64(std::string_view text, uint64_t* value) {
  if (text.empty() || text.front() == '-') return false;
  const char* end = text.data() + text.size();
  const auto result = std::from_chars(text.data(), end, *value);
  return result.ec == std::errc() && result.ptr == end;
}

}  // namespace freedog
