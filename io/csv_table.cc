#include "io/csv_table.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "core/error.h"

namespace uwsfm {
namespace {

std::string_view Trim(std::string_view text) {
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.front()))) text.remove_prefix(1);
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.remove_suffix(1);
  return text;
}

std::string Lower(std::string_view text) {
  std::string lower(text);
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return lower;
}

// A line's fields. A field may be quoted as spreadsheet tools write them (RFC 4180): "a, b" is
// one field, "" inside quotes is one quote. A quoted field must close on its line.
std::vector<std::string> SplitFields(std::string_view line, const std::string& path, int line_number) {
  std::vector<std::string> fields;
  std::size_t at = 0;
  for (;;) {
    const std::size_t column = fields.size() + 1;
    std::size_t start = at;
    while (start < line.size() && (line[start] == ' ' || line[start] == '\t')) ++start;
    if (start < line.size() && line[start] == '"') {
      std::string field;
      std::size_t k = start + 1;
      for (;; ++k) {
        if (k >= line.size()) throw InputError(path, line_number, column, "quoted field has no closing quote on its line");
        if (line[k] != '"') {
          field += line[k];
        } else if (k + 1 < line.size() && line[k + 1] == '"') {
          field += '"';
          ++k;
        } else {
          break;
        }
      }
      const std::size_t comma = line.find(',', k + 1);
      if (!Trim(line.substr(k + 1, comma - (k + 1))).empty()) {
        throw InputError(path, line_number, column, "text after the closing quote of a quoted field");
      }
      fields.push_back(std::move(field));
      if (comma == std::string_view::npos) break;
      at = comma + 1;
      continue;
    }
    const std::size_t comma = line.find(',', at);
    fields.emplace_back(Trim(line.substr(at, comma - at)));
    if (comma == std::string_view::npos) break;
    at = comma + 1;
  }
  return fields;
}

}  // namespace

std::optional<double> ParseFiniteDouble(std::string_view text) {
  text = Trim(text);
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  double value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || error != std::errc() || end != text.data() + text.size() || !std::isfinite(value)) {
    return std::nullopt;
  }
  return value;
}

CsvTable CsvTable::Read(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw InputError(path, 0, 0, "cannot open file");
  std::ostringstream text;
  text << file.rdbuf();
  if (file.bad()) throw InputError(path, 0, 0, "read error");
  return Parse(text.str(), path);
}

CsvTable CsvTable::Parse(std::string_view text, const std::string& path) {
  CsvTable table;
  table.path_ = path;
  if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);
  int line_number = 0;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    start = end + 1;
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (Trim(line).empty()) continue;
    std::vector<std::string> fields = SplitFields(line, path, line_number);
    if (table.header_.empty()) {
      for (std::string& name : fields) name = Lower(name);
      for (std::size_t i = 0; i < fields.size(); ++i) {
        if (fields[i].empty()) throw InputError(path, line_number, i + 1, "empty column name");
        if (std::count(fields.begin(), fields.end(), fields[i]) > 1) {
          throw InputError(path, line_number, i + 1, "column '" + fields[i] + "' appears twice");
        }
      }
      table.header_ = std::move(fields);
      continue;
    }
    if (fields.size() != table.header_.size()) {
      throw InputError(path, line_number, 0,
                       "expected " + std::to_string(table.header_.size()) + " fields as in the header, got " +
                           std::to_string(fields.size()));
    }
    table.rows_.push_back(Row{line_number, std::move(fields)});
  }
  if (table.header_.empty()) throw InputError(path, 0, 0, "file is empty (expected a header line)");
  return table;
}

std::optional<int> CsvTable::FindColumn(std::string_view name) const {
  const auto it = std::find(header_.begin(), header_.end(), Lower(name));
  if (it == header_.end()) return std::nullopt;
  return static_cast<int>(it - header_.begin());
}

int CsvTable::RequireColumn(std::string_view name) const {
  const std::optional<int> column = FindColumn(name);
  if (!column) throw InputError(path_, 1, 0, "missing column '" + std::string(name) + "'");
  return *column;
}

double CsvTable::Number(const Row& row, int column) const {
  const std::string& field = row.fields.at(column);
  const std::optional<double> value = ParseFiniteDouble(field);
  if (!value) {
    const std::string what = field.empty() ? "is empty" : "is not a finite number: '" + field + "'";
    throw InputError(path_, row.line, column + 1, "field '" + header_[column] + "' " + what);
  }
  return *value;
}

const std::string& CsvTable::Text(const Row& row, int column) const { return row.fields.at(column); }

}  // namespace uwsfm
