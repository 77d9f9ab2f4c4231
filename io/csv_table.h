#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace uwsfm {

// A comma-separated file with a header line naming its columns, as users write them by hand
// or export them from navigation software: a UTF-8 BOM, CRLF line ends, blank lines, spaces
// around fields and extra columns are all accepted, and so are fields in double quotes as
// spreadsheet tools write them ("a, b"; "" for a quote). Column names compare case-insensitively.
class CsvTable {
 public:
  struct Row {
    int line = 0;  // 1-based line number in the file
    std::vector<std::string> fields;
  };

  // Throws InputError naming the file for a missing or unreadable file, an empty file, a
  // row whose field count differs from the header's, or a quoted field left open on its line.
  static CsvTable Read(const std::string& path);
  static CsvTable Parse(std::string_view text, const std::string& path_for_messages);

  const std::string& Path() const { return path_; }
  const std::vector<std::string>& Header() const { return header_; }
  const std::vector<Row>& Rows() const { return rows_; }

  // 0-based index of a column, or nullopt.
  std::optional<int> FindColumn(std::string_view name) const;
  bool HasColumn(std::string_view name) const { return FindColumn(name).has_value(); }
  // Throws InputError "file:1: missing column 'name'".
  int RequireColumn(std::string_view name) const;

  // A finite number from a field; throws InputError "file:line:column: field 'name': ...".
  double Number(const Row& row, int column) const;
  const std::string& Text(const Row& row, int column) const;

 private:
  std::string path_;
  std::vector<std::string> header_;
  std::vector<Row> rows_;
};

// Parses a whole string as a finite double (no trailing characters); nullopt otherwise.
std::optional<double> ParseFiniteDouble(std::string_view text);

}  // namespace uwsfm
