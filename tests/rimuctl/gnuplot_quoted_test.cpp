// tools/gnuplot_quoted.hpp, which rimuctl report and rimu-cal share: the quoted text is what
// gnuplot itself reads back, character for character, for the names a user can give.
#include <gtest/gtest.h>

#include <string>

#include "tests/daemon/rimud_process.hpp"
#include "tools/gnuplot_quoted.hpp"

namespace {

using rimu::tools::gnuplot_quoted;

TEST(GnuplotQuoted, DoublesTheQuoteAndNothingElse) {
  EXPECT_EQ(gnuplot_quoted(""), "''");
  EXPECT_EQ(gnuplot_quoted("flight.png"), "'flight.png'");
  EXPECT_EQ(gnuplot_quoted("it's"), "'it''s'");
  EXPECT_EQ(gnuplot_quoted("''"), "''''''");
  EXPECT_EQ(gnuplot_quoted(R"(C:\logs\"a")"), R"('C:\logs\"a"')");
}

// gnuplot's `print` (gnuplot from PATH, as the tools run it) writes the string to stderr: a
// quote cannot end it; a ; or $ or backslash inside it is no command, no variable, no escape.
TEST(GnuplotQuoted, GnuplotReadsBackTheSameText) {
  for (const std::string text : {"/tmp/it's here.png", "a'; system('false'); b='", R"(\n $x "y" ; #z)"}) {
    const auto r = rimu::test::run_process({"/usr/bin/env", "gnuplot", "-e", "print " + gnuplot_quoted(text)});
    ASSERT_EQ(r.exit_status, 0) << r.err;
    EXPECT_EQ(r.err, text + "\n");
  }
}

}  // namespace
