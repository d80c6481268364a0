#include "io/text_parse.h"

#include <cctype>
#include <charconv>
#include <cstdio>

#include "core/error.h"

namespace semap {

std::vector<double> ParseNumbers(std::string_view text, const std::filesystem::path& path,
                                 int line_number) {
  std::vector<double> numbers;
  size_t pos = 0;
  while (pos < text.size()) {
    while (pos < text.size() && std::isspace(static_cast<unsigned char>(text[pos]))) ++pos;
    if (pos == text.size()) break;
    size_t end = pos;
    while (end < text.size() && !std::isspace(static_cast<unsigned char>(text[end]))) ++end;
    const std::string_view token = text.substr(pos, end - pos);
    double value = 0;
    const auto result = std::from_chars(token.data(), token.data() + token.size(), value);
    if (result.ec != std::errc() || result.ptr != token.data() + token.size()) {
      throw Error(path, "line " + std::to_string(line_number) + ": '" + std::string(token) +
                            "' is not a number");
    }
    numbers.push_back(value);
    pos = end;
  }
  return numbers;
}

std::vector<std::string> SplitLines(const std::string& text) {
  std::vector<std::string> lines;
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(std::move(line));
    start = end + 1;
  }
  return lines;
}

std::string FormatNumber(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.12e", value);
  return buffer;
}

}  // namespace semap
