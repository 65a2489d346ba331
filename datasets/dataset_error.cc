#include "datasets/dataset_error.h"

namespace freedog {
namespace {

// "imu.csv:12: column 'wx': not a number: 'abc'" — the compiler-style prefix lets editors
// jump to the location.
std::string FormatMessage(const std::string& file, int line, const std::string& field,
                          const std::string& what) {
  std::string message = file;
  if (line > 0) message += ":" + std::to_string(line);
  message += ": ";
  if (!field.empty()) message += "field '" + field + "': ";
  message += what;
  return message;
}

}  // namespace

DatasetError::DatasetError(const std::string& file, int line, const std::string& field,
                           const std::string& what)
    : std::runtime_error(FormatMessage(file, line, field, what)),
      file_(file),
      line_(line),
      field_(field),
      reason_(what) {}

}  // namespace freedog
