// The text toolkit (text.hpp).
#include "text/text.hpp"

#include <cmath>

namespace georient::text {

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_blank(s.back())) s.remove_suffix(1);
  return s;
}

bool is_blank_text(std::string_view s) { return trim(s).empty(); }

std::string lower(std::string_view s) {
  std::string r(s);
  for (char& c : r) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return r;
}

std::string upper(std::string_view s) {
  std::string r(s);
  for (char& c : r) {
    if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
  }
  return r;
}

const char* number_error_name(NumberError e) {
  switch (e) {
    case NumberError::kNone:
      return "";
    case NumberError::kEmpty:
      return "empty field";
    case NumberError::kNotANumber:
      return "not a number";
    case NumberError::kOutOfRange:
      return "out of the range of a double";
    case NumberError::kNotFinite:
      return "not a finite number";
  }
  return "not a number";
}

NumberError parse_finite(std::string_view token, double& out) {
  double v = 0.0;
  const NumberError e = parse_number(token, v);
  if (e != NumberError::kNone) return e;
  out = v;
  return std::isfinite(v) ? NumberError::kNone : NumberError::kNotFinite;
}

std::string shortest(double value) {
  std::string s;
  append_shortest(s, value);
  return s;
}

std::string shortest_fixed(double value) {
  char buffer[400];  // the longest shortest fixed form: "-0." 323 zeros and 17 digits
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::fixed);
  if (r.ec != std::errc()) return shortest(value);  // cannot happen for 400 bytes; be safe
  return std::string(buffer, r.ptr);
}

void append_fixed(std::string& out, double value, int decimals) {
  char buffer[420];  // 309 integer digits, the point and up to 100 decimals
  if (decimals < 0) decimals = 0;
  if (decimals > 100) decimals = 100;
  const auto r =
      std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::fixed, decimals);
  if (r.ec != std::errc()) {
    append_shortest(out, value);
    return;
  }
  out.append(buffer, r.ptr);
}

std::optional<std::size_t> read_quoted(std::string_view line, std::size_t open, std::string& out) {
  std::size_t i = open + 1;
  while (i < line.size()) {
    if (line[i] == '"') {
      if (i + 1 < line.size() && line[i + 1] == '"') {  // "" is an escaped quote
        out += '"';
        i += 2;
        continue;
      }
      return i + 1;
    }
    out += line[i++];
  }
  return std::nullopt;
}

void append_quoted(std::string& out, std::string_view text) {
  out += '"';
  for (const char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
}

bool strip_bom(std::string& line) {
  if (line.compare(0, kUtf8Bom.size(), kUtf8Bom) != 0) return false;
  line.erase(0, kUtf8Bom.size());
  return true;
}

bool strip_cr(std::string& line) {
  if (line.empty() || line.back() != '\r') return false;
  line.pop_back();
  return true;
}

std::size_t invalid_utf8_at(std::string_view s) {
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    std::size_t len = 0;
    unsigned cp = 0;
    if (c < 0x80) {
      ++i;
      continue;
    } else if (c >= 0xC2 && c <= 0xDF) {
      len = 2;
      cp = c & 0x1F;
    } else if (c >= 0xE0 && c <= 0xEF) {
      len = 3;
      cp = c & 0x0F;
    } else if (c >= 0xF0 && c <= 0xF4) {
      len = 4;
      cp = c & 0x07;
    } else {
      return i;
    }
    if (i + len > s.size()) return i;
    for (std::size_t k = 1; k < len; ++k) {
      const auto cc = static_cast<unsigned char>(s[i + k]);
      if ((cc & 0xC0) != 0x80) return i;
      cp = (cp << 6) | (cc & 0x3F);
    }
    if ((len == 3 && cp < 0x800) || (len == 4 && cp < 0x10000) || cp > 0x10FFFF ||
        (cp >= 0xD800 && cp <= 0xDFFF)) {
      return i;
    }
    i += len;
  }
  return std::string_view::npos;
}

LineRead read_line(std::streambuf& in, std::string& line, std::size_t max_bytes) {
  line.clear();
  using traits = std::streambuf::traits_type;
  traits::int_type c = in.sbumpc();
  if (traits::eq_int_type(c, traits::eof())) return LineRead::kEnd;
  while (!traits::eq_int_type(c, traits::eof())) {
    const char ch = traits::to_char_type(c);
    if (ch == '\n') break;
    if (line.size() >= max_bytes) return LineRead::kTooLong;
    line.push_back(ch);
    c = in.sbumpc();
  }
  strip_cr(line);  // CRLF
  return LineRead::kLine;
}

}  // namespace georient::text
