#ifndef FREEDOG_DATASETS_NUMBER_FORMAT_H_
#define FREEDOG_DATASETS_NUMBER_FORMAT_H_

#include <cstdint>
#include <string>
#include <string_view>

namespace freedog {

// The shortest text for a double that reads back bit-identical (at most 17 significant
// digits, max_digits10). Every number the dataset writers emit goes through here so that a
// write/read round trip is lossless.
std::string FormatDouble(double value);

// Strict parsers: the whole text must be consumed (no leading/trailing spaces, no
// trailing junk). Return false on any failure instead of guessing. ParseFiniteDouble also
// rejects NaN and infinities, which no dataset field may hold.
bool ParseDouble(std::string_view text, double* value);
bool ParseFiniteDouble(std::string_view text, double* value);
bool ParseInt64(std::string_view text, int64_t* value);
bool ParseUint64(std::string_view text, uint64_t* value);

}  // namespace freedog

#endif  // FREEDOG_DATASETS_NUMBER_FORMAT_H_
