// SPDX-License-Identifier: GPL-3.0-or-later
#include "io/text_parsing.h"

#include <sml/error.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <memory>

namespace sml {
namespace internal {

std::string read_whole_file(const std::filesystem::path& path)
{
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw Input_error(path, "missing");
  if (std::filesystem::is_directory(path, ec)) throw Input_error(path, "is a directory, expected a file");
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!file) throw Input_error(path, "cannot be opened for reading");
  std::string text;
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec) text.reserve(static_cast<std::size_t>(size));
  char buffer[1 << 16];
  std::size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, file.get())) > 0) text.append(buffer, n);
  if (std::ferror(file.get())) throw Input_error(path, "read error");
  return text;
}

Text_lines::Text_lines(const std::filesystem::path& path) : m_path(path), m_text(read_whole_file(path))
{
  // A UTF-8 byte order mark (Windows editors write one) is not part of the first line.
  if (m_text.compare(0, 3, "\xEF\xBB\xBF") == 0) m_pos = 3;
}

bool Text_lines::next(std::string_view& line)
{
  if (m_pos >= m_text.size()) return false;
  std::size_t end = m_text.find('\n', m_pos);
  if (end == std::string::npos) end = m_text.size();
  std::size_t stop = end;
  if (stop > m_pos && m_text[stop - 1] == '\r') --stop;
  line = std::string_view(m_text).substr(m_pos, stop - m_pos);
  m_pos = end + 1;
  ++m_line;
  return true;
}

std::string_view strip_comment(std::string_view line)
{
  const std::size_t hash = line.find('#');
  return hash == std::string_view::npos ? line : line.substr(0, hash);
}

std::string_view trim(std::string_view s)
{
  std::size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t' || s[b] == '\r')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t' || s[e - 1] == '\r')) --e;
  return s.substr(b, e - b);
}

void split_whitespace(std::string_view s, std::vector<std::string_view>& tokens)
{
  tokens.clear();
  std::size_t i = 0;
  const std::size_t n = s.size();
  while (i < n) {
    while (i < n && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r')) ++i;
    if (i == n) break;
    std::size_t j = i;
    while (j < n && s[j] != ' ' && s[j] != '\t' && s[j] != '\r') ++j;
    tokens.push_back(s.substr(i, j - i));
    i = j;
  }
}

namespace {
template <typename T>
bool parse_integer(std::string_view s, T& value)
{
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const auto result = std::from_chars(s.data(), s.data() + s.size(), value);
  return result.ec == std::errc() && result.ptr == s.data() + s.size();
}
} // namespace

bool parse_int(std::string_view s, int& value) { return parse_integer(s, value); }
bool parse_long(std::string_view s, long long& value) { return parse_integer(s, value); }

bool parse_double(std::string_view s, double& value)
{
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const auto result = std::from_chars(s.data(), s.data() + s.size(), value);
  return result.ec == std::errc() && result.ptr == s.data() + s.size() && std::isfinite(value);
}

std::string quoted(std::string_view token)
{
  if (token.size() > 40) return "'" + std::string(token.substr(0, 37)) + "...'";
  return "'" + std::string(token) + "'";
}

} // namespace internal
} // namespace sml
