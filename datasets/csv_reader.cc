#include "datasets/csv_reader.h"

#include <cmath>

#include "datasets/dataset_error.h"
#include "datasets/number_format.h"

namespace freedog {
namespace {

std::string_view Trim(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.remove_suffix(1);
  return text;
}

}  // namespace

CsvReader::CsvReader(const std::string& path, const std::string& display_name)
    : stream_(path), display_name_(display_name) {
  if (!stream_) throw DatasetError(display_name_, 0, "", "cannot open file");
  std::string text;
  if (!ReadLine(&text)) throw DatasetError(display_name_, 1, "", "missing header line");
  std::vector<std::string_view> fields;
  Split(text, &fields);
  for (size_t i = 0; i < fields.size(); ++i) {
    if (fields[i].empty()) {
      throw DatasetError(display_name_, 1, "", "empty column name at position " + std::to_string(i + 1));
    }
    header_.emplace_back(fields[i]);
  }
  // A first line of numbers means the header is missing: say so rather than complain
  // about the "column names".
  double number = 0.0;
  if (ParseDouble(header_[0], &number)) {
    FailHeader(header_[0], "missing header line (the first line holds numbers)");
  }
  for (size_t i = 0; i < header_.size(); ++i) {
    for (size_t j = 0; j < i; ++j) {
      if (header_[i] == header_[j]) FailHeader(header_[i], "duplicate column");
    }
  }
}

int CsvReader::ColumnIndex(const std::string& name) const {
  for (size_t i = 0; i < header_.size(); ++i) {
    if (header_[i] == name) return static_cast<int>(i);
  }
  return -1;
}

bool CsvReader::ReadLine(std::string* text) {
  if (!std::getline(stream_, *text)) return false;
  ++line_;
  if (!text->empty() && text->back() == '\r') text->pop_back();
  return true;
}

void CsvReader::Split(const std::string& text, std::vector<std::string_view>* fields) const {
  fields->clear();
  std::string_view rest(text);
  while (true) {
    const size_t comma = rest.find(',');
    fields->push_back(Trim(rest.substr(0, comma)));
    if (comma == std::string_view::npos) break;
    rest.remove_prefix(comma + 1);
  }
}

bool CsvReader::NextRow() {
  if (!ReadLine(&row_text_)) {
    if (stream_.bad()) Fail(-1, "read error");
    return false;
  }
  if (Trim(row_text_).empty()) Fail(-1, "empty line");
  Split(row_text_, &row_);
  if (row_.size() != header_.size()) {
    Fail(-1, "expected " + std::to_string(header_.size()) + " columns (as in the header), got " +
                 std::to_string(row_.size()));
  }
  return true;
}

std::string_view CsvReader::Field(size_t column) const { return row_.at(column); }

double CsvReader::Double(size_t column) const {
  double value = 0.0;
  const std::string_view text = Field(column);
  if (!ParseDouble(text, &value)) Fail(column, "not a number: '" + std::string(text) + "'");
  if (!std::isfinite(value)) Fail(column, "NaN or infinite value: '" + std::string(text) + "'");
  return value;
}

int64_t CsvReader::Int64(size_t column) const {
  int64_t value = 0;
  const std::string_view text = Field(column);
  if (!ParseInt64(text, &value)) {
    Fail(column, "not an integer (int64): '" + std::string(text) + "'");
  }
  return value;
}

void CsvReader::Fail(int column, const std::string& what) const {
  const std::string field = column >= 0 && column < static_cast<int>(header_.size()) ? header_[column] : "";
  throw DatasetError(display_name_, line_, field, what);
}

void CsvReader::FailHeader(const std::string& field, const std::string& what) const {
  throw DatasetError(display_name_, 1, field, what);
}

}  // namespace freedog
