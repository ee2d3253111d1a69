#include "common/csv.h"

#include <algorithm>
#include <cctype>

namespace voiceface {

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        fields.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        fields.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.emplace_back();
    } else if (c != '\r') {
      fields.back() += c;
    }
  }
  for (auto& f : fields) {
    const auto first = f.find_first_not_of(" \t"), last = f.find_last_not_of(" \t");
    f = first == std::string::npos ? std::string() : f.substr(first, last - first + 1);
  }
  return fields;
}

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string quoted = "\"";
  for (const char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

namespace {
std::string lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}
}  // namespace

CsvReader::CsvReader(std::istream& in) : in_(in) {
  std::string header;
  if (!std::getline(in_, header)) return;
  has_header_ = true;
  if (header.rfind("\xef\xbb\xbf", 0) == 0) header.erase(0, 3);
  const std::vector<std::string> names = split_csv_line(header);
  for (std::size_t i = 0; i < names.size(); ++i) columns_[lower(names[i])] = i;
}

bool CsvReader::has_column(const std::string& name) const { return columns_.count(lower(name)) > 0; }

bool CsvReader::next() {
  std::string text;
  while (std::getline(in_, text)) {
    ++line_;
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
    fields_ = split_csv_line(text);
    return true;
  }
  return false;
}

std::string CsvReader::field(const std::string& name) const {
  const auto it = columns_.find(lower(name));
  return it != columns_.end() && it->second < fields_.size() ? fields_[it->second] : std::string();
}

}  // namespace voiceface
