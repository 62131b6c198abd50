// The text toolkit of the file readers and writers (lib/src/text/text.hpp), tested directly.
#include "text/text.hpp"

#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace georient::text {
namespace {

std::uint64_t bits(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

double from_bits(std::uint64_t b) {
  double v;
  std::memcpy(&v, &b, sizeof v);
  return v;
}

// Significant digits of a decimal as to_chars writes it ("-1.25e-07" -> 3, "1200" -> 2).
int significant_digits(const std::string& s) {
  std::string digits;
  for (const char c : s.substr(0, s.find_first_of("eE"))) {
    if (c >= '0' && c <= '9') digits += c;
  }
  const auto first = digits.find_first_not_of('0');
  if (first == std::string::npos) return 1;
  const auto last = digits.find_last_not_of('0');
  return static_cast<int>(last - first + 1);
}

// Checks that shortest(v) reads back to `v` bit for bit, is no longer than the shortest
// scientific form, and that this form has the fewest significant digits: one fewer does not
// round-trip. (An integer up to ~1e22 may print all its digits in fixed notation when that is
// fewer characters than the exponent form.)
void expect_shortest_round_trip(double v) {
  const std::string text = shortest(v);
  SCOPED_TRACE("value bits " + std::to_string(bits(v)) + " written as " + text);
  double back = 0.5;
  ASSERT_EQ(parse_number(text, back), NumberError::kNone);
  EXPECT_EQ(bits(back), bits(v));
  if (!std::isfinite(v)) return;
  char sci[64];
  const auto r = std::to_chars(sci, sci + sizeof sci, v, std::chars_format::scientific);
  const std::string scientific(sci, r.ptr);
  EXPECT_LE(text.size(), scientific.size()) << scientific;
  const int d = significant_digits(scientific);
  if (d >= 2) {
    char shorter[64];
    std::snprintf(shorter, sizeof shorter, "%.*e", d - 2, v);  // d - 1 significant digits
    double other = 0.0;  // beyond the range (max double rounded up) or another double
    const bool read = parse_number(std::string_view(shorter), other) == NumberError::kNone;
    EXPECT_FALSE(read && bits(other) == bits(v)) << "a shorter decimal round-trips: " << shorter;
  }
}

TEST(Text, ShortestDecimalsRoundTripRandomDoubles) {
  std::mt19937_64 rng(20261215);
  for (int i = 0; i < 20000; ++i) {
    const double v = from_bits(rng());  // every exponent, sign and mantissa
    if (std::isnan(v)) continue;
    expect_shortest_round_trip(v);
  }
}

TEST(Text, ShortestDecimalsRoundTripSubnormalsAndEdges) {
  std::mt19937_64 rng(7);
  for (int i = 0; i < 5000; ++i) {
    // Exponent field 0: subnormals of both signs.
    const std::uint64_t b = (rng() & 0x000FFFFFFFFFFFFFull) | (rng() & 0x8000000000000000ull);
    expect_shortest_round_trip(from_bits(b));
  }
  for (const double v :
       {0.0, -0.0, std::numeric_limits<double>::denorm_min(), -std::numeric_limits<double>::min(),
        std::numeric_limits<double>::max(), std::numeric_limits<double>::lowest(),
        std::numeric_limits<double>::epsilon(), 0.1, 1.0 / 3.0, 1e22, 1e23, 5e-324, 461594.3437}) {
    expect_shortest_round_trip(v);
  }
  EXPECT_EQ(shortest(0.0), "0");
  EXPECT_EQ(shortest(-0.0), "-0");  // the sign of zero survives
  EXPECT_EQ(shortest(0.1), "0.1");
  EXPECT_EQ(shortest(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(shortest(-std::numeric_limits<double>::infinity()), "-inf");
}

TEST(Text, ShortestFloatsAndIntegers) {
  std::mt19937 rng(11);
  for (int i = 0; i < 20000; ++i) {
    const std::uint32_t b = rng();
    float v;
    std::memcpy(&v, &b, sizeof v);
    if (std::isnan(v)) continue;
    std::string s;
    append_shortest(s, v);
    float back = 0.5f;
    ASSERT_EQ(parse_number(s, back), NumberError::kNone) << s;
    std::uint32_t back_bits;
    std::memcpy(&back_bits, &back, sizeof back_bits);
    EXPECT_EQ(back_bits, b) << s;
  }
  std::string s;
  append_shortest(s, std::numeric_limits<std::int64_t>::min());
  s += ' ';
  append_shortest(s, std::numeric_limits<std::uint64_t>::max());
  EXPECT_EQ(s, "-9223372036854775808 18446744073709551615");
}

TEST(Text, FixedDecimals) {
  std::string s;
  append_fixed(s, 2.675, 2);  // the double is 2.67499999...: correctly rounded down
  s += ' ';
  append_fixed(s, 1.005, 2);  // 1.00499999...
  s += ' ';
  append_fixed(s, -0.5, 0);
  s += ' ';
  append_fixed(s, 123456.789, 4);
  EXPECT_EQ(s, "2.67 1.00 -0 123456.7890");
  EXPECT_EQ(shortest_fixed(1e22), "10000000000000000000000");
  EXPECT_EQ(shortest_fixed(1.5e-7), "0.00000015");
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1e7, 1e7);
  for (int i = 0; i < 2000; ++i) {
    const double v = u(rng);
    double back = 0.0;
    ASSERT_EQ(parse_number(shortest_fixed(v), back), NumberError::kNone);
    EXPECT_EQ(bits(back), bits(v));
  }
}

TEST(Text, EveryNumberErrorCause) {
  double v = 42.0;
  EXPECT_EQ(parse_number("", v), NumberError::kEmpty);
  for (const char* bad :
       {"+", "-", "1.5x", " 1", "1 ", "0x10", "1,5", "--1", "++1", "+-1", "e5", ".", "1e", "1..2",
        "\xEF\xBB\xBF"
        "1"}) {
    EXPECT_EQ(parse_number(bad, v), NumberError::kNotANumber) << bad;
  }
  for (const char* big : {"1e999", "-1e999", "1e400"}) {
    EXPECT_EQ(parse_number(big, v), NumberError::kOutOfRange) << big;
  }
  EXPECT_EQ(v, 42.0);  // unchanged by every failure
  EXPECT_EQ(parse_number("+1.25e2", v), NumberError::kNone);
  EXPECT_EQ(v, 125.0);
  EXPECT_EQ(parse_number("-0", v), NumberError::kNone);
  EXPECT_TRUE(v == 0.0 && std::signbit(v));
  // inf and nan are doubles, but not finite ones.
  EXPECT_EQ(parse_number("inf", v), NumberError::kNone);
  EXPECT_TRUE(std::isinf(v));
  for (const char* nf : {"inf", "-inf", "+inf", "infinity", "nan", "-nan"}) {
    EXPECT_EQ(parse_finite(nf, v), NumberError::kNotFinite) << nf;
  }
  EXPECT_EQ(parse_finite("", v), NumberError::kEmpty);
  EXPECT_EQ(parse_finite("1e999", v), NumberError::kOutOfRange);
  EXPECT_EQ(parse_finite("x", v), NumberError::kNotANumber);
  EXPECT_EQ(parse_finite("3.5", v), NumberError::kNone);
  EXPECT_EQ(v, 3.5);
  // Integers: beyond the type is out of range; a fraction or a sign on unsigned is no number.
  std::uint8_t u8 = 9;
  EXPECT_EQ(parse_number("300", u8), NumberError::kOutOfRange);
  EXPECT_EQ(parse_number("-1", u8), NumberError::kNotANumber);
  EXPECT_EQ(parse_number("3.0", u8), NumberError::kNotANumber);
  EXPECT_EQ(u8, 9);
  EXPECT_EQ(parse_number("+255", u8), NumberError::kNone);
  EXPECT_EQ(u8, 255);
  std::int64_t i64 = 0;
  EXPECT_EQ(parse_number("-9223372036854775808", i64), NumberError::kNone);
  EXPECT_EQ(i64, std::numeric_limits<std::int64_t>::min());
  EXPECT_EQ(parse_number("9223372036854775808", i64), NumberError::kOutOfRange);
  // The words of the messages (the CLI tests match them).
  EXPECT_STREQ(number_error_name(NumberError::kNone), "");
  EXPECT_STREQ(number_error_name(NumberError::kEmpty), "empty field");
  EXPECT_STREQ(number_error_name(NumberError::kNotANumber), "not a number");
  EXPECT_STREQ(number_error_name(NumberError::kOutOfRange), "out of the range of a double");
  EXPECT_STREQ(number_error_name(NumberError::kNotFinite), "not a finite number");
}

TEST(Text, BlanksAndCase) {
  EXPECT_EQ(trim(" \t\r\v\f\nx y \t"), "x y");
  EXPECT_EQ(trim("   "), "");
  EXPECT_TRUE(is_blank_text(" \t\r"));
  EXPECT_TRUE(is_blank_text(""));
  EXPECT_FALSE(is_blank_text(" . "));
  EXPECT_FALSE(is_blank('\0'));
  EXPECT_FALSE(is_blank('\xA0'));  // a UTF-8 continuation byte (of NBSP) is no blank
  EXPECT_EQ(lower("EaSTing_[M] \xC3\x84"), "easting_[m] \xC3\x84");  // UTF-8 bytes unchanged
  EXPECT_EQ(upper("lat_n \xC3\xA4"), "LAT_N \xC3\xA4");
}

TEST(Text, ByteOrderMarkAndLineEnds) {
  std::string line = "\xEF\xBB\xBFid,x,y,z";
  EXPECT_TRUE(strip_bom(line));
  EXPECT_EQ(line, "id,x,y,z");
  EXPECT_FALSE(strip_bom(line));  // only one
  line = "\xEF\xBBid";            // a partial mark is data
  EXPECT_FALSE(strip_bom(line));
  EXPECT_EQ(line, "\xEF\xBBid");
  line = "a\xEF\xBB\xBF";  // not at the start
  EXPECT_FALSE(strip_bom(line));
  line = "a\r";
  EXPECT_TRUE(strip_cr(line));
  EXPECT_EQ(line, "a");
  EXPECT_FALSE(strip_cr(line));
}

TEST(Text, QuotedFieldsWithSeparatorsAndQuotes) {
  std::string out;
  const std::string line = "\"a,b;c \"\"q\"\"\t#\",next";
  const auto end = read_quoted(line, 0, out);
  ASSERT_TRUE(end.has_value());
  EXPECT_EQ(out, "a,b;c \"q\"\t#");
  EXPECT_EQ(line.substr(*end), ",next");
  out.clear();
  EXPECT_FALSE(read_quoted("\"abc", 0, out).has_value());
  EXPECT_FALSE(read_quoted("\"ab\"\"", 0, out).has_value());  // "" is a quote, not the end
  out.clear();
  const auto empty = read_quoted("x,\"\",y", 2, out);
  ASSERT_TRUE(empty.has_value());
  EXPECT_EQ(*empty, 4u);
  EXPECT_EQ(out, "");
  // Round trip of random texts made of separators, quotes, blanks and UTF-8.
  const std::vector<std::string> pieces = {",", ";", "\"", "\"\"", " ", "\t", "#", "a", "\xC3\xA9"};
  std::mt19937 rng(5);
  for (int i = 0; i < 2000; ++i) {
    std::string value;
    const int n = static_cast<int>(rng() % 8);
    for (int k = 0; k < n; ++k) value += pieces[rng() % pieces.size()];
    std::string written = "id,";
    append_quoted(written, value);
    written += ",tail";
    std::string back;
    const auto after = read_quoted(written, 3, back);
    ASSERT_TRUE(after.has_value()) << written;
    EXPECT_EQ(back, value);
    EXPECT_EQ(written.substr(*after), ",tail");
  }
}

TEST(Text, ReadLine) {
  std::istringstream in("a\r\nb\n\nc\rd\nlast");
  std::string line;
  std::vector<std::string> lines;
  LineRead r;
  while ((r = read_line(*in.rdbuf(), line, 100)) == LineRead::kLine) lines.push_back(line);
  EXPECT_EQ(r, LineRead::kEnd);
  EXPECT_EQ(lines, (std::vector<std::string>{"a", "b", "", "c\rd", "last"}));
  std::istringstream limit("12345\n123456\n");
  EXPECT_EQ(read_line(*limit.rdbuf(), line, 5), LineRead::kLine);  // exactly the limit
  EXPECT_EQ(line, "12345");
  EXPECT_EQ(read_line(*limit.rdbuf(), line, 5), LineRead::kTooLong);
  EXPECT_EQ(line, "12345");
  std::istringstream empty("");
  EXPECT_EQ(read_line(*empty.rdbuf(), line, 5), LineRead::kEnd);
}

TEST(Text, InvalidUtf8) {
  EXPECT_EQ(invalid_utf8_at("P\xC3\xA9"
                            "1 \xE2\x82\xAC \xF0\x9F\x98\x80"),
            std::string::npos);
  EXPECT_EQ(invalid_utf8_at("ab\xC0\xAF"), 2u);        // overlong '/'
  EXPECT_EQ(invalid_utf8_at("\xED\xA0\x80"), 0u);      // a surrogate
  EXPECT_EQ(invalid_utf8_at("\xF4\x90\x80\x80"), 0u);  // above U+10FFFF
  EXPECT_EQ(invalid_utf8_at("a\xE2\x82"), 1u);         // cut short
  EXPECT_EQ(invalid_utf8_at("\xE0\x80\x80"), 0u);      // overlong 3-byte form
  EXPECT_EQ(invalid_utf8_at("x\x80"), 1u);             // a lone continuation byte
}

}  // namespace
}  // namespace georient::text
