// Private to engine/scene: how text a user wrote is echoed in a message.
// Whatever a file holds, a message stays one readable line of bounded length:
// bytes that would not print (control characters, bytes that are not UTF-8)
// are shown as \xNN, and a long value is cut with "...".
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace servosim::scene::detail {

// How long an echoed value, and an echoed path, may grow (in characters, an
// escape \xNN counting 4).
constexpr std::size_t kEchoValueChars = 80;
constexpr std::size_t kEchoPathChars = 240;

// `text` with non-printable bytes escaped, cut after max_chars characters
// (then ending in "..."). keep_newlines: '\n' stays (message bodies).
std::string printable(std::string_view text, std::size_t max_chars = kEchoValueChars, bool keep_newlines = false);

// 'text', printable and cut (the way every message quotes a value).
std::string echoed(std::string_view text, std::size_t max_chars = kEchoValueChars);

// The length of the valid UTF-8 sequence at text[at] (1 to 4 bytes), or 0
// when the bytes there are not one (a stray continuation byte, an overlong
// form, a surrogate, a truncated sequence). ASCII control characters count
// as valid (1): the caller decides about them.
std::size_t utf8_sequence_length(std::string_view text, std::size_t at);

// The first byte of `text` that has no place in a name, a number or a path
// written in a scene: a control character (U+0000-U+001F, U+007F) or a byte
// that is not valid UTF-8. npos when there is none.
std::size_t find_unprintable(std::string_view text);

}  // namespace servosim::scene::detail
