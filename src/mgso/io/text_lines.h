#pragma once
// Helpers for the line-oriented text files of datasets (rgb.txt, times.txt, groundtruth.txt,
// CSVs): split into numbered data lines, skipping blanks and '#' comments, and parse numbers
// with errors that name the file and line.

#include <string>
#include <string_view>
#include <vector>

namespace mgso::io {

struct TextLine {
  int number = 0;    // 1-based line number in the file
  std::string text;  // without the line break and surrounding spaces
};

// Non-empty lines that do not start with '#' (CR LF endings accepted).
std::vector<TextLine> SplitDataLines(const std::string& text);
// Tokens separated by spaces, tabs or (when comma_separated) commas.
std::vector<std::string> SplitTokens(std::string_view text, bool comma_separated = false);
// Every token as a double; InputError(source, line.number, ...) naming a bad token.
std::vector<double> ParseNumbers(const TextLine& line, const std::string& source,
                                 bool comma_separated = false);
double ParseNumber(std::string_view token, const std::string& source, int line_number);

}  // namespace mgso::io
