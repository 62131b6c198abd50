// The text toolkit of the file readers and writers (io, geodesy, workflow, report, batch): one
// contract for blanks, case, numbers, shortest decimals, quoted fields, the UTF-8 BOM, UTF-8
// checks and line reading. Internal (not installed): no public header includes it. Standard
// library only, locale-free (the C locale's rules whatever the process locale is).
#pragma once

#include <charconv>
#include <cstddef>
#include <optional>
#include <streambuf>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>

namespace georient::text {

// ---------------------------------------------------------------------------------------------
// Blanks and case (ASCII only: other bytes, UTF-8 included, are never blanks nor changed)

/// A blank: ' ', '\t', '\n', '\v', '\f', '\r' (C's isspace in the C locale).
constexpr bool is_blank(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\v' || c == '\f' || c == '\r';
}
/// `s` without leading and trailing blanks (a view into `s`).
std::string_view trim(std::string_view s);
/// True for an empty or all-blank `s`.
bool is_blank_text(std::string_view s);
/// ASCII A-Z -> a-z; every other byte unchanged.
std::string lower(std::string_view s);
/// ASCII a-z -> A-Z; every other byte unchanged.
std::string upper(std::string_view s);

// ---------------------------------------------------------------------------------------------
// Numbers: the whole token, C syntax (std::from_chars), exact (correctly rounded), an optional
// leading '+'; no blanks, no hexadecimal, no thousands separators.

/// Why a token is not the number asked for.
enum class NumberError {
  kNone,        ///< a number
  kEmpty,       ///< the token is empty ("" — a lone "+" is kNotANumber)
  kNotANumber,  ///< not (only) a number in C syntax: "1.5x", "1,5", "+", "+-1", "0x10", " 1"
  kOutOfRange,  ///< beyond the type: "1e999" or "1e-999" for a double, "300" for uint8_t
  kNotFinite,   ///< "inf", "nan": a double but not a finite one (parse_finite only)
};

/// The cause as the readers' messages word it: "empty field", "not a number", "out of the
/// range of a double", "not a finite number" ("" for kNone). kOutOfRange is worded for a double.
const char* number_error_name(NumberError e);

/// A value of type T (integer, float, double); inf and nan are values of float and double.
/// `out` is unchanged unless the result is kNone.
template <typename T>
NumberError parse_number(std::string_view token, T& out) {
  static_assert(std::is_arithmetic_v<T> && !std::is_same_v<T, bool>);
  if (token.empty()) return NumberError::kEmpty;
  if (token.front() == '+') {  // from_chars rejects a leading '+'; "+-1" is no number either
    token.remove_prefix(1);
    if (!token.empty() && token.front() == '-') return NumberError::kNotANumber;
  }
  T v{};
  const auto r = std::from_chars(token.data(), token.data() + token.size(), v);
  if (r.ptr != token.data() + token.size() || r.ec == std::errc::invalid_argument) {
    return NumberError::kNotANumber;
  }
  if (r.ec == std::errc::result_out_of_range) return NumberError::kOutOfRange;
  if (r.ec != std::errc()) return NumberError::kNotANumber;
  out = v;
  return NumberError::kNone;
}

/// A finite double: parse_number, and kNotFinite for inf and nan (`out` is then set to it).
NumberError parse_finite(std::string_view token, double& out);

// ---------------------------------------------------------------------------------------------
// Shortest decimals: the shortest text that reads back (parse_number) to the same value, bit
// for bit (-0 stays "-0"; inf, nan are "inf", "-inf", "nan"). Never truncated, no locale.

template <typename T>
void append_shortest(std::string& out, T value) {
  static_assert(std::is_arithmetic_v<T> && !std::is_same_v<T, bool>);
  char buffer[64];  // a double's shortest form is at most 24 characters
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, r.ptr);
}
/// The shortest decimal of a double, in scientific or fixed notation, whichever is shorter.
std::string shortest(double value);
/// The shortest round-trip decimal in fixed notation (no exponent: 1e+22 is 22 digits).
std::string shortest_fixed(double value);
/// `value` with exactly `decimals` (0 to 100) digits after the point, correctly rounded.
void append_fixed(std::string& out, double value, int decimals);

// ---------------------------------------------------------------------------------------------
// Quoted fields (RFC 4180 style: a field "..." where "" stands for one '"')

/// `line[open]` is the opening '"': appends the field's text (quotes unescaped) to `out` and
/// returns the index just after the closing quote, or nullopt when the line ends before it.
std::optional<std::size_t> read_quoted(std::string_view line, std::size_t open, std::string& out);
/// Appends `text` quoted: '"', the text with each '"' doubled, '"'. read_quoted reads it back.
void append_quoted(std::string& out, std::string_view text);

// ---------------------------------------------------------------------------------------------
// Lines and encodings

inline constexpr std::string_view kUtf8Bom = "\xEF\xBB\xBF";
/// Removes a UTF-8 byte order mark at the start of `line` (the first line of a file, as some
/// Windows tools write it); true when there was one.
bool strip_bom(std::string& line);
/// Removes one trailing '\r' (a CRLF line end); true when there was one.
bool strip_cr(std::string& line);
/// Byte offset of the first invalid UTF-8 sequence in `s`, or npos. Rejects overlong forms,
/// surrogates and code points above U+10FFFF (RFC 3629).
std::size_t invalid_utf8_at(std::string_view s);

enum class LineRead { kLine, kEnd, kTooLong };
/// Reads one line into `line` without its '\n' and without a '\r' before it (CRLF): kLine; kEnd
/// at the end of the input with nothing read (a last line without '\n' is a line); kTooLong
/// when more than `max_bytes` bytes (a final '\r' included) come before the '\n' (`line` then
/// holds the first `max_bytes`, and the input is left inside the line). Reads the streambuf
/// directly: no stream state is set.
LineRead read_line(std::streambuf& in, std::string& line, std::size_t max_bytes);

}  // namespace georient::text
