#pragma once

#include <stdexcept>
#include <string>

namespace uwsfm {

// Bad input from the user's files: the message names the file (and line, column and field
// where known), so the command can print it as one line and exit non-zero.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
  // "file:line:column: message"; a line or column of 0 is left out.
  InputError(const std::string& file, int line, int column, const std::string& message);
};

// `message` as one line for the command's error line: the line breaks some libraries put in
// their messages (OpenCV's) become spaces, trailing ones go.
std::string OneLine(std::string message);

}  // namespace uwsfm
