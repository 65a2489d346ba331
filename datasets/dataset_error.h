#ifndef FREEDOG_DATASETS_DATASET_ERROR_H_
#define FREEDOG_DATASETS_DATASET_ERROR_H_

#include <stdexcept>
#include <string>

namespace freedog {

// The one exception the dataset readers throw. It carries where the problem is so that a
// user can open the file and go to the line: file (relative to the dataset folder, or the
// path given for stand-alone files such as TUM trajectories), 1-based line (the CSV header
// is line 1; 0 when the problem concerns the whole file, e.g. it is missing) and the field
// or column name (empty when not applicable).
class DatasetError : public std::runtime_error {
 public:
  DatasetError(const std::string& file, int line, const std::string& field, const std::string& what);

  const std::string& file() const { return file_; }
  int line() const { return line_; }
  const std::string& field() const { return field_; }
  // The description without the location prefix.
  const std::string& reason() const { return reason_; }

 private:
  std::string file_;
  int line_;
  std::string field_;
  std::string reason_;
};

}  // namespace freedog

#endif  // FREEDOG_DATASETS_DATASET_ERROR_H_
