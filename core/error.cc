#include "core/error.h"

namespace uwsfm {
namespace {

std::string Locate(const std::string& file, int line, int column) {
  std::string where = file;
  if (line > 0) where.append(":").append(std::to_string(line));
  if (line > 0 && column > 0) where.append(":").append(std::to_string(column));
  return where.append(": ");
}

}  // namespace

InputError::InputError(const std::string& file, int line, int column, const std::string& message)
    : std::runtime_error(Locate(file, line, column) + message) {}

}  // namespace uwsfm
