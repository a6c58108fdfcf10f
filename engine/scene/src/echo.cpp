#include "echo.hpp"

#include <cstdio>

namespace servosim::scene::detail {

namespace {

bool is_control(unsigned char c) { return c < 0x20 || c == 0x7f; }

std::string hex_escape(unsigned char c) {
  char buf[5];
  std::snprintf(buf, sizeof buf, "\\x%02X", c);
  return buf;
}

}  // namespace

std::size_t utf8_sequence_length(std::string_view text, std::size_t at) {
  const auto byte = [&](std::size_t i) { return static_cast<unsigned char>(text[i]); };
  const unsigned char lead = byte(at);
  if (lead < 0x80) return 1;
  std::size_t length = 0;
  unsigned char low = 0x80, high = 0xBF;  // the range of the second byte
  if (lead >= 0xC2 && lead <= 0xDF) {
    length = 2;
  } else if (lead >= 0xE0 && lead <= 0xEF) {
    length = 3;
    if (lead == 0xE0) low = 0xA0;   // overlong
    if (lead == 0xED) high = 0x9F;  // surrogates
  } else if (lead >= 0xF0 && lead <= 0xF4) {
    length = 4;
    if (lead == 0xF0) low = 0x90;   // overlong
    if (lead == 0xF4) high = 0x8F;  // beyond U+10FFFF
  } else {
    return 0;
  }
  if (at + length > text.size()) return 0;
  if (byte(at + 1) < low || byte(at + 1) > high) return 0;
  for (std::size_t i = 2; i < length; ++i)
    if (byte(at + i) < 0x80 || byte(at + i) > 0xBF) return 0;
  // U+0080-U+009F (C1 controls) do not print either.
  if (lead == 0xC2 && byte(at + 1) <= 0x9F) return 0;
  return length;
}

std::size_t find_unprintable(std::string_view text) {
  for (std::size_t i = 0; i < text.size();) {
    const std::size_t n = utf8_sequence_length(text, i);
    if (n == 0 || (n == 1 && is_control(static_cast<unsigned char>(text[i])))) return i;
    i += n;
  }
  return std::string_view::npos;
}

std::string printable(std::string_view text, std::size_t max_chars, bool keep_newlines) {
  std::string out;
  std::size_t chars = 0;
  for (std::size_t i = 0; i < text.size();) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    const std::size_t n = utf8_sequence_length(text, i);
    std::string piece;
    if (n == 1 && (!is_control(c) || (keep_newlines && c == '\n'))) piece.assign(1, static_cast<char>(c));
    else if (n > 1) piece.assign(text.substr(i, n));
    else piece = hex_escape(c);
    const std::size_t width = n > 1 ? 1 : piece.size();
    if (chars + width > max_chars) return out + "...";
    out += piece;
    chars += width;
    i += n == 0 ? 1 : n;
  }
  return out;
}

std::string echoed(std::string_view text, std::size_t max_chars) { return "'" + printable(text, max_chars) + "'"; }

}  // namespace servosim::scene::detail
