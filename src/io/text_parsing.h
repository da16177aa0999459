// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_IO_TEXT_PARSING_H
#define SML_IO_TEXT_PARSING_H

// Line-oriented parsing of the text files of a scene folder, with line
// numbers for the error messages. The whole file is read once into memory and
// lines are string_views into it: no allocation per line or per token.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace sml {
namespace internal {

/// Reads a whole file; \throws Input_error "<path>: missing" / "cannot be read".
std::string read_whole_file(const std::filesystem::path& path);

class Text_lines
{
public:
  explicit Text_lines(const std::filesystem::path& path);

  /// The next line, without its end-of-line characters (\n or \r\n).
  /// Returns false at the end of the file.
  bool next(std::string_view& line);
  /// 1-based number of the line last returned by next().
  std::size_t line_number() const { return m_line; }
  const std::filesystem::path& path() const { return m_path; }

private:
  std::filesystem::path m_path;
  std::string m_text;
  std::size_t m_pos = 0;
  std::size_t m_line = 0;
};

/// The part of `line` before the first '#'.
std::string_view strip_comment(std::string_view line);
std::string_view trim(std::string_view s);
/// Splits on spaces and tabs into `tokens` (cleared first).
void split_whitespace(std::string_view s, std::vector<std::string_view>& tokens);

/// Whole-token parses (no trailing characters); doubles must be finite.
bool parse_int(std::string_view s, int& value);
bool parse_long(std::string_view s, long long& value);
bool parse_double(std::string_view s, double& value);

/// "'<token>'" quoted for messages, shortened when very long.
std::string quoted(std::string_view token);

} // namespace internal
} // namespace sml

#endif // SML_IO_TEXT_PARSING_H
