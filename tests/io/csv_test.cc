// The CSV reader (csv.h): what it reads is checked like a scenario, each error naming line and column.
#include <gtest/gtest.h>

#include <string>

#include "knuckle/io/csv.h"
#include "knuckle/io/errors.h"

using namespace knuckle;

namespace {

// Guards against: a repeated column crashed `render`.
TEST(CsvReader, ARepeatedColumnAShortRowAndANonNumberAreInputErrorsNamingLineAndColumn) {
  auto message = [](const std::string& text) {
    try {
      const CsvTable t(text, "trace.csv");
      for (size_t i = 0; i < t.rows(); ++i) t.number(i, t.column("b", "b"));
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "trace.csv");
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message("a,b,a\n1,2,3\n").find("line 1, column 'a': named twice in the header (columns 1 and 3)"),
            std::string::npos);
  EXPECT_NE(message("a,b\n1\n").find("line 2: expected 2 fields as in the header, got 1"), std::string::npos);
  EXPECT_NE(message("a,b\n1,2\n3,x\n").find("line 3, column 'b': expected a finite number, got 'x'"), std::string::npos);
  EXPECT_NE(message("a,b\n1,nan\n").find("expected a finite number"), std::string::npos);
  EXPECT_NE(message("a,b\n1,2.5e999\n").find("expected a finite number"), std::string::npos);
  EXPECT_NE(message("a,c\n1,2\n").find("column 'b': missing"), std::string::npos);
  EXPECT_NE(message("").find("no header"), std::string::npos);
  EXPECT_EQ(message("a,b\r\n1,2\r\n"), "accepted");
}

}  // namespace
