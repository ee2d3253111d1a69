#pragma once
// The CSV dialect of the files people write by hand or in a spreadsheet (batch
// manifests, review clip lists, ratings): comma-separated, double quotes quote, "" inside
// quotes is a quote, fields trimmed of surrounding spaces and tabs, a trailing CR dropped.
#include <istream>
#include <map>
#include <string>
#include <vector>

namespace voiceface {

// One line split into its fields (at least one, possibly empty).
std::vector<std::string> split_csv_line(const std::string& line);

// A field as CSV writes it: quoted when it holds a comma, a quote or a line break.
std::string csv_field(const std::string& text);

// A CSV file with a header row, read one row at a time: the header's names are matched
// case-insensitively (a spreadsheet's byte-order mark is dropped), blank lines are passed
// over, and a row that lacks a column reads as "" there.
class CsvReader {
public:
  // Reads the header line; has_header() is false for an empty stream.
  explicit CsvReader(std::istream& in);
  bool has_header() const { return has_header_; }
  bool has_column(const std::string& name) const;
  // Moves to the next non-blank row; false at the end.
  bool next();
  // The current row's line number in the file (the header is line 1).
  long line() const { return line_; }
  std::string field(const std::string& name) const;

private:
  std::istream& in_;
  bool has_header_ = false;
  long line_ = 1;
  std::map<std::string, std::size_t> columns_;
  std::vector<std::string> fields_;
};

}  // namespace voiceface
