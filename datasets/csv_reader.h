#ifndef FREEDOG_DATASETS_CSV_READER_H_
#define FREEDOG_DATASETS_CSV_READER_H_

#include <cstdint>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

namespace freedog {

// Reads a comma-separated file with a header line and does the bookkeeping every dataset
// parser needs for its error messages: which file, which 1-based line (the header is line
// 1), which column. Every failure throws DatasetError with that location.
//
// Accepted syntax, deliberately small: one record per line, fields separated by ',',
// spaces and tabs around a field ignored, "\r\n" line ends accepted, no quoting (no
// dataset field may contain a comma). Empty lines are errors: a truncated or hand-edited
// file should not load silently.
class CsvReader {
 public:
  // Opens `path`; `display_name` (e.g. "imu.csv") is what errors call the file. Throws if
  // the file cannot be opened or has no header line.
  CsvReader(const std::string& path, const std::string& display_name);

  const std::string& display_name() const { return display_name_; }
  const std::vector<std::string>& header() const { return header_; }
  // Index of `name` in the header, or -1.
  int ColumnIndex(const std::string& name) const;

  // Advances to the next record; false at the end of the file. Throws if the record's
  // field count differs from the header's.
  bool NextRow();
  // Line number of the current record (1 while only the header has been read).
  int line() const { return line_; }

  std::string_view Field(size_t column) const;
  // Field parsed as a finite double / int64; throws naming the column on failure
  // ("not a number", "NaN or infinite value").
  double Double(size_t column) const;
  int64_t Int64(size_t column) const;

  // Throws DatasetError at the current line; column < 0 means no particular column.
  [[noreturn]] void Fail(int column, const std::string& what) const;
  // Throws DatasetError at the header line (line 1) about column `field`.
  [[noreturn]] void FailHeader(const std::string& field, const std::string& what) const;

 private:
  bool ReadLine(std::string* text);
  void Split(const std::string& text, std::vector<std::string_view>* fields) const;

  std::ifstream stream_;
  std::string display_name_;
  std::vector<std::string> header_;
  std::string row_text_;
  std::vector<std::string_view> row_;
  int line_ = 0;
};

}  // namespace freedog

#endif  // FREEDOG_DATASETS_CSV_READER_H_
