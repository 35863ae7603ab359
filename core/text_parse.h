// Strict parsing helpers for the small text formats of RGB-D recordings
// (TUM lists, pose matrices, Redwood .log files).
//
// Every number is checked (no silent zeros from atof), NaN and infinity are
// rejected, and every error names "file:line" and the offending token.
#pragma once

#include <istream>
#include <string>
#include <string_view>
#include <vector>

namespace facet::text {

struct Line {
  int number = 0;                   // 1-based line number in the source
  std::vector<std::string_view> tokens;  // whitespace separated, views into `text`
  std::string text;
};

// Reads `in` line by line, skipping blank lines and lines starting with '#'.
// Lines longer than `max_line_chars` are an error (protects against binary
// junk being read as one giant line).
class LineReader {
 public:
  LineReader(std::istream& in, std::string source_name,
             size_t max_line_chars = 1 << 16);
  // Returns false at end of input.
  bool next(Line& line);
  const std::string& source() const { return source_; }

 private:
  std::istream& in_;
  std::string source_;
  size_t max_line_chars_;
  int line_number_ = 0;
};

// "file:line" for messages.
std::string where(const std::string& source, int line);

// Parses a finite double; throws InputError naming source:line otherwise.
double parseDouble(std::string_view token, const std::string& source, int line);
// Parses a non-negative integer that fits in an int.
int parseIndex(std::string_view token, const std::string& source, int line);

// Checks the token count of a line.
void expectTokens(const Line& line, size_t count, const std::string& source,
                  const char* what);

}  // namespace facet::text
