#pragma once
// Strict number parsing for the text formats, with messages that name file and line.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace semap {

/// Parses whitespace-separated numbers from `text` (any non-number token is an error naming
/// `path`, `line_number` and the token). NaN and inf parse; callers decide if they are allowed.
std::vector<double> ParseNumbers(std::string_view text, const std::filesystem::path& path,
                                 int line_number);

/// Splits into lines, dropping a trailing '\r' from each.
std::vector<std::string> SplitLines(const std::string& text);

/// Prints a double with enough digits to read back the same value (%.12e as KITTI does).
std::string FormatNumber(double value);

}  // namespace semap
