#pragma once
// Text for the gnuplot scripts the tools write (rimuctl report, rimu-cal's plot): a path or a
// title as a single-quoted string, so that a quote in a file name cannot end the string early
// and turn the rest into commands, and a backslash stays a backslash.

#include <string>
#include <string_view>

namespace rimu::tools {

// A gnuplot single-quoted string: '' is its only escape (a backslash is taken as it is).
inline std::string gnuplot_quoted(std::string_view text) {
  std::string out = "'";
  for (char c : text) {
    out += c;
    if (c == '\'') out += '\'';
  }
  return out + "'";
}

}  // namespace rimu::tools
