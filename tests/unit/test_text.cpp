#include <gtest/gtest.h>

#include <cmath>

#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/text.hpp"

using namespace dgkit;

TEST(Text, DatetimeIsExactToTheNanosecond) {
  std::int64_t ns = 0;
  ASSERT_TRUE(text::parse_datetime_ns("2011-09-26 13:02:25.964389445", ns));
  // 2011-09-26 is day 15243 after the epoch.
  EXPECT_EQ(ns, ((15243LL * 24 + 13) * 60 + 2) * 60 * 1'000'000'000LL + 25'964'389'445LL);
  ASSERT_TRUE(text::parse_datetime_ns("1970-01-01 00:00:00.5", ns));
  EXPECT_EQ(ns, 500'000'000);
  ASSERT_TRUE(text::parse_datetime_ns("2000-02-29 00:00:00", ns));
  EXPECT_EQ(ns, 951782400LL * 1'000'000'000LL);
}

TEST(Text, DatetimeRejectsMalformed) {
  std::int64_t ns;
  for (const char* bad : {"2011-09-26 13:02:2x.964", "2011-02-30 00:00:00", "2011-09-26",
                          "2011-09-26 13:02:25.1234567890", "2011-09-26 13:02:25.", "", "2011-09-26 24:00:00"})
    EXPECT_FALSE(text::parse_datetime_ns(bad, ns)) << bad;
}

TEST(Text, NumbersParseWholeTokensOnly) {
  double d;
  std::int64_t i;
  EXPECT_TRUE(text::parse_double("-1.5e-3", d));
  EXPECT_EQ(d, -1.5e-3);
  EXPECT_TRUE(text::parse_double("+2", d));
  EXPECT_FALSE(text::parse_double("1.5x", d));
  EXPECT_FALSE(text::parse_double("", d));
  EXPECT_TRUE(text::parse_double("nan", d));  // parsed; callers reject non-finite values
  EXPECT_TRUE(std::isnan(d));
  EXPECT_TRUE(text::parse_int64("0001317034945", i));
  EXPECT_EQ(i, 1317034945);
  EXPECT_FALSE(text::parse_int64("12.0", i));
  EXPECT_FALSE(text::parse_int64("99999999999999999999", i));
}

TEST(Text, FormatDoubleRoundTrips) {
  for (double v : {0.1, 1.0 / 3.0, -1.2219096732051, 49.011212804408, 1e-300, 6.02e23}) {
    double back;
    ASSERT_TRUE(text::parse_double(text::format_double(v), back));
    EXPECT_EQ(back, v);
  }
}

TEST(Text, SplitKeepsEmptyFieldsAndSplitWsDropsBlanks) {
  EXPECT_EQ(text::split("a,,b", ',').size(), 3u);
  const auto t = text::split_ws("  1 2\t3 \r");
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t[2], "3");
}

TEST(Text, SafeNamesAndContainedPaths) {
  EXPECT_TRUE(text::is_safe_name("2011_09_26_drive_0001_sync"));
  EXPECT_FALSE(text::is_safe_name("a,b"));
  EXPECT_FALSE(text::is_safe_name(".."));
  EXPECT_FALSE(text::is_safe_name(""));
  EXPECT_TRUE(is_contained_relative_path("images/s/0001.png"));
  EXPECT_FALSE(is_contained_relative_path("../x.png"));
  EXPECT_FALSE(is_contained_relative_path("images/../../x.png"));
  EXPECT_FALSE(is_contained_relative_path("/etc/passwd"));
  EXPECT_FALSE(is_contained_relative_path("images//x.png"));
  EXPECT_FALSE(is_contained_relative_path("images\\x.png"));
}

TEST(Text, PrintableEscapesBinaryAndKeepsUtf8) {
  using text::printable;
  EXPECT_EQ(printable("plain, with\ttab\nand newline"), "plain, with\ttab\nand newline");
  EXPECT_EQ(printable("caf\xc3\xa9 \xe2\x89\xa5 1 \xf0\x9f\x9a\x97"), "caf\xc3\xa9 \xe2\x89\xa5 1 \xf0\x9f\x9a\x97");
  EXPECT_EQ(printable(std::string("a\0b", 3)), "a\\x00b");
  EXPECT_EQ(printable("\x1b[31mred\r\x7f"), "\\x1b[31mred\\x0d\\x7f");
  EXPECT_EQ(printable("5\xfe"
                      "1.75"),
            "5\\xfe1.75");                                           // stray byte
  EXPECT_EQ(printable("\xc3"), "\\xc3");                             // truncated sequence
  EXPECT_EQ(printable("\xc0\xaf"), "\\xc0\\xaf");                    // overlong '/'
  EXPECT_EQ(printable("\xed\xa0\x80"), "\\xed\\xa0\\x80");           // UTF-16 surrogate
  EXPECT_EQ(printable("\xf4\x90\x80\x80"), "\\xf4\\x90\\x80\\x80");  // above U+10FFFF
  EXPECT_EQ(printable("\xc2\x85"), "\\xc2\\x85");                    // C1 control NEL
  const std::string messy = "\xff\x01 ok \xe2\x82";
  EXPECT_EQ(printable(printable(messy)), printable(messy));
  EXPECT_TRUE(text::is_printable(printable(messy)));
  EXPECT_FALSE(text::is_printable(messy));
  EXPECT_TRUE(text::is_printable("caf\xc3\xa9"));
}

TEST(Text, ErrorsEscapeQuotedBytes) {
  const DataError e("in\xff.csv", 3, "column 'x': expected a number, got '\x01\x02'");
  EXPECT_STREQ(e.what(), "file 'in\\xff.csv' line 3: column 'x': expected a number, got '\\x01\\x02'");
  EXPECT_EQ(e.file(), "in\xff.csv");  // the path itself is kept for the program
  EXPECT_STREQ(UsageError("--env '\x1b]0;x'").what(), "--env '\\x1b]0;x'");
  // An option error's rest (what a tool prints after the flag) is escaped too.
  const OptionError o("env", "'\x1b]0;x'", "not a valid label");
  EXPECT_EQ(o.field(), "env");
  EXPECT_EQ(o.rest(), " = '\\x1b]0;x': not a valid label");
}
