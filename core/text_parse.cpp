#include "core/text_parse.h"

#include <charconv>
#include <cmath>

#include "core/error.h"

namespace facet::text {

LineReader::LineReader(std::istream& in, std::string source_name,
                       size_t max_line_chars)
    : in_(in), source_(std::move(source_name)), max_line_chars_(max_line_chars) {}

bool LineReader::next(Line& line) {
  std::string raw;
  while (std::getline(in_, raw)) {
    ++line_number_;
    if (raw.size() > max_line_chars_)
      throw InputError(where(source_, line_number_),
                       "line is longer than " + std::to_string(max_line_chars_) +
                           " characters (not a text file?)");
    if (!raw.empty() && raw.back() == '\r') raw.pop_back();
    if (raw.find('\0') != std::string::npos)
      throw InputError(where(source_, line_number_),
                       "contains a NUL byte (not a text file?)");
    size_t first = raw.find_first_not_of(" \t");
    if (first == std::string::npos || raw[first] == '#') continue;
    line.number = line_number_;
    line.text = std::move(raw);
    line.tokens.clear();
    std::string_view view(line.text);
    size_t pos = 0;
    while (pos < view.size()) {
      size_t start = view.find_first_not_of(" \t,", pos);
      if (start == std::string_view::npos) break;
      size_t end = view.find_first_of(" \t,", start);
      if (end == std::string_view::npos) end = view.size();
      line.tokens.push_back(view.substr(start, end - start));
      pos = end;
    }
    return true;
  }
  if (in_.bad())
    throw InputError(source_, "read error after line " + std::to_string(line_number_));
  return false;
}

std::string where(const std::string& source, int line) {
  return source + ":" + std::to_string(line);
}

namespace {
std::string shown(std::string_view token) {
  std::string s(token.substr(0, 40));
  for (char& c : s)
    if (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) > 126) c = '?';
  return token.size() > 40 ? s + "..." : s;
}
}  // namespace

double parseDouble(std::string_view token, const std::string& source, int line) {
  const char* begin = token.data();
  const char* end = token.data() + token.size();
  if (begin != end && *begin == '+') {  // from_chars rejects a leading '+'
    ++begin;
    if (begin != end && *begin == '-') begin = end;  // "+-5" is not a number
  }
  double value = 0.0;
  auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr != end || begin == end)
    throw InputError(where(source, line), "expected a number, got '" + shown(token) + "'");
  if (!std::isfinite(value))
    throw InputError(where(source, line), "number is not finite: '" + shown(token) + "'");
  return value;
}

int parseIndex(std::string_view token, const std::string& source, int line) {
  int value = 0;
  auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (ec != std::errc() || ptr != token.data() + token.size() || token.empty() || value < 0)
    throw InputError(where(source, line),
                     "expected a non-negative integer, got '" + shown(token) + "'");
  return value;
}

void expectTokens(const Line& line, size_t count, const std::string& source,
                  const char* what) {
  if (line.tokens.size() != count)
    throw InputError(where(source, line.number),
                     std::string("expected ") + std::to_string(count) + " values (" + what +
                         "), found " + std::to_string(line.tokens.size()));
}

}  // namespace facet::text
