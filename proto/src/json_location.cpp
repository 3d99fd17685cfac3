// Where a syntax error is: a scanner that reads JSON text token by token, as nlohmann's lexer cuts
// it, keeping the JSON Pointer of the value being read, up to the offending token.

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <functional>
#include <limits>
#include <system_error>
#include <utility>
#include <vector>

#include "json_value.h"

namespace uamp::proto {

std::string FormatJsonSyntaxError(const JsonSyntaxError& error) {
  std::string text =
      "line " + std::to_string(error.line) + ", column " + std::to_string(error.column);
  if (!error.pointer.empty()) text += " (at " + error.pointer + ")";
  return text + ": " + error.reason;
}

namespace detail {
namespace {

bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }
bool IsDigit(std::string_view text, std::size_t i) {
  return i < text.size() && text[i] >= '0' && text[i] <= '9';
}

enum class TokenKind { kString, kNumber, kOther };

// [start, end) as the lexer reads it. A token that breaks the grammar ends just past the byte that
// breaks it (text.size() + 1 when the text ends first): the byte the lexer stopped at.
struct Token {
  std::size_t start = 0;
  std::size_t end = 0;
  TokenKind kind = TokenKind::kOther;
  bool valid = true;
};

// A number: the longest prefix that is a JSON number (the lexer stops there and leaves the rest
// for the next token, as in "01"), or up to the byte that breaks the grammar ("1.x", "-]").
Token LexNumber(std::string_view text, std::size_t start) {
  Token token{.start = start, .kind = TokenKind::kNumber};
  std::size_t i = start;
  const auto broken = [&](std::size_t at) {
    token.end = at + 1;
    token.valid = false;
    return token;
  };
  if (text[i] == '-') ++i;
  if (!IsDigit(text, i)) return broken(i);
  if (text[i] == '0') {
    ++i;
  } else {
    while (IsDigit(text, i)) ++i;
  }
  if (i < text.size() && text[i] == '.') {
    if (!IsDigit(text, ++i)) return broken(i);
    while (IsDigit(text, i)) ++i;
  }
  if (i < text.size() && (text[i] == 'e' || text[i] == 'E')) {
    ++i;
    if (i < text.size() && (text[i] == '+' || text[i] == '-')) ++i;
    if (!IsDigit(text, i)) return broken(i);
    while (IsDigit(text, i)) ++i;
  }
  token.end = i;
  return token;
}

// `true`, `false` or `null`, read while the bytes match it.
Token LexLiteral(std::string_view text, std::size_t start, std::string_view word) {
  std::size_t k = 1;
  while (k < word.size() && start + k < text.size() && text[start + k] == word[k]) ++k;
  if (k == word.size()) return {.start = start, .end = start + k};
  return {.start = start, .end = start + k + 1, .valid = false};
}

// A string up to its closing quote. What is wrong inside one (an escape, a control character, bytes
// that are not UTF-8) lies between its quotes, so the string is the offending token.
Token LexString(std::string_view text, std::size_t start) {
  for (std::size_t i = start + 1; i < text.size(); ++i) {
    if (text[i] == '\\') {
      ++i;
    } else if (text[i] == '"') {
      return {.start = start, .end = i + 1, .kind = TokenKind::kString};
    }
  }
  return {.start = start, .end = text.size() + 1, .kind = TokenKind::kString, .valid = false};
}

Token Lex(std::string_view text, std::size_t start) {
  const char c = text[start];
  if (c == '"') return LexString(text, start);
  if (c == '-' || IsDigit(text, start)) return LexNumber(text, start);
  if (c == 't') return LexLiteral(text, start, "true");
  if (c == 'f') return LexLiteral(text, start, "false");
  if (c == 'n') return LexLiteral(text, start, "null");
  const bool structural = c == '{' || c == '}' || c == '[' || c == ']' || c == ':' || c == ',';
  return {.start = start, .end = start + 1, .valid = structural};
}

void AppendUtf8(std::uint32_t code, std::string* out) {
  if (code < 0x80) {
    *out += static_cast<char>(code);
  } else if (code < 0x800) {
    *out += static_cast<char>(0xC0 | (code >> 6));
    *out += static_cast<char>(0x80 | (code & 0x3F));
  } else if (code < 0x10000) {
    *out += static_cast<char>(0xE0 | (code >> 12));
    *out += static_cast<char>(0x80 | ((code >> 6) & 0x3F));
    *out += static_cast<char>(0x80 | (code & 0x3F));
  } else {
    *out += static_cast<char>(0xF0 | (code >> 18));
    *out += static_cast<char>(0x80 | ((code >> 12) & 0x3F));
    *out += static_cast<char>(0x80 | ((code >> 6) & 0x3F));
    *out += static_cast<char>(0x80 | (code & 0x3F));
  }
}

std::uint32_t Hex4(std::string_view text, std::size_t at) {
  std::uint32_t code = 0;
  if (at + 4 > text.size()) return 0;
  std::from_chars(text.data() + at, text.data() + at + 4, code, 16);
  return code;
}

// The key a string token (a well-formed one: the parser read past it) stands for.
std::string DecodeString(std::string_view quoted) {
  std::string out;
  if (quoted.size() < 2) return out;
  const std::string_view text = quoted.substr(1, quoted.size() - 2);
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '\\' || i + 1 >= text.size()) {
      out += text[i];
      continue;
    }
    const char e = text[++i];
    switch (e) {
      case 'b':
        out += '\b';
        break;
      case 'f':
        out += '\f';
        break;
      case 'n':
        out += '\n';
        break;
      case 'r':
        out += '\r';
        break;
      case 't':
        out += '\t';
        break;
      case 'u': {
        std::uint32_t code = Hex4(text, i + 1);
        i += 4;
        if (code >= 0xD800 && code <= 0xDBFF && i + 6 < text.size() &&
            text.substr(i + 1, 2) == "\\u") {
          const std::uint32_t low = Hex4(text, i + 3);
          code = 0x10000 + ((code - 0xD800) << 10) + (low - 0xDC00);
          i += 6;
        }
        AppendUtf8(code, &out);
        break;
      }
      default:
        out += e;  // '"', '\\', '/'
    }
  }
  return out;
}

// Does this number token (valid grammar) overflow a double, as the parser finds? from_chars says
// out of range for underflow too (1e-999), which the parser takes as 0.
bool Overflows(std::string_view number) {
  double value = 0;
  const std::from_chars_result parsed =
      std::from_chars(number.data(), number.data() + number.size(), value);
  if (parsed.ec != std::errc::result_out_of_range) return false;
  // The decimal exponent of the leading digit (mantissa digits before the point, minus zeros
  // after it) plus the exponent: at least 0 means a magnitude of at least 1.
  std::size_t i = number.starts_with('-') ? 1 : 0;
  long long magnitude = 0;
  while (i < number.size() && number[i] == '0') ++i;
  const bool integer_part = i < number.size() && number[i] >= '1' && number[i] <= '9';
  while (i < number.size() && number[i] >= '0' && number[i] <= '9') {
    ++magnitude;
    ++i;
  }
  if (i < number.size() && number[i] == '.') {
    ++i;
    if (!integer_part) {
      while (i < number.size() && number[i] == '0') {
        --magnitude;
        ++i;
      }
    }
    while (i < number.size() && number[i] >= '0' && number[i] <= '9') ++i;
  }
  long long exponent = 0;
  if (i + 1 < number.size()) {  // 'e' or 'E', then digits
    ++i;
    const bool negative = number[i] == '-';
    if (number[i] == '+' || number[i] == '-') ++i;
    constexpr long long kSaturated = std::numeric_limits<long long>::max() / 16;
    for (; i < number.size(); ++i) {
      exponent = std::min(kSaturated, exponent * 10 + (number[i] - '0'));
    }
    if (negative) exponent = -exponent;
  }
  return magnitude + exponent > 0;
}

// Reads the text token by token, keeping where it is, until `stop` picks the offending token.
class Locator {
 public:
  explicit Locator(std::string_view text) : text_(text) {}

  // The position of the first token `stop` takes (the end of the text when none), the pointer of
  // the value being read there, and the token's text (empty at the end).
  struct Found {
    std::size_t offset = 0;
    std::string pointer;
    std::string_view token;
  };
  Found Find(const std::function<bool(const Token&)>& stop) {
    std::size_t i = 0;
    for (;;) {
      while (i < text_.size() && IsSpace(text_[i])) ++i;
      if (i >= text_.size()) return {text_.size(), Pointer(), {}};
      const Token token = Lex(text_, i);
      if (stop(token)) {
        return {token.start, Pointer(), text_.substr(token.start, token.end - token.start)};
      }
      Take(token);
      // A broken token was cut just past the byte that breaks it: read on from that byte.
      i = token.valid ? token.end : std::max(token.start + 1, token.end - 1);
    }
  }

 private:
  enum class State { kKey, kColon, kValue, kNext };
  struct Frame {
    bool is_object = false;
    State state = State::kValue;
    std::string key;          // Object: the member's key.
    std::size_t members = 0;  // Array: the elements read.
  };

  void Take(const Token& token) {
    const char c = text_[token.start];
    if (c == '{' || c == '[') {
      frames_.push_back({.is_object = c == '{', .state = c == '{' ? State::kKey : State::kValue});
    } else if (c == '}' || c == ']') {
      if (!frames_.empty()) frames_.pop_back();
      ValueDone();
    } else if (c == ':') {
      if (!frames_.empty() && frames_.back().state == State::kColon) {
        frames_.back().state = State::kValue;
      }
    } else if (c == ',') {
      if (!frames_.empty()) {
        frames_.back().state = frames_.back().is_object ? State::kKey : State::kValue;
      }
    } else if (token.kind == TokenKind::kString && token.valid && !frames_.empty() &&
               frames_.back().is_object && frames_.back().state == State::kKey) {
      frames_.back().key = DecodeString(text_.substr(token.start, token.end - token.start));
      frames_.back().state = State::kColon;
    } else {
      ValueDone();
    }
  }

  void ValueDone() {
    if (frames_.empty()) return;
    Frame& frame = frames_.back();
    if (!frame.is_object && frame.state == State::kValue) ++frame.members;
    frame.state = State::kNext;
  }

  // The value being read: a member once its key is read, an element once a value may come.
  std::string Pointer() const {
    std::string pointer;
    for (const Frame& frame : frames_) {
      if (frame.is_object && (frame.state == State::kColon || frame.state == State::kValue)) {
        pointer = PointerAppend(pointer, frame.key);
      } else if (!frame.is_object && frame.state == State::kValue) {
        pointer = PointerAppend(pointer, frame.members);
      } else {
        break;
      }
    }
    return pointer;
  }

  std::string_view text_;
  std::vector<Frame> frames_;
};

JsonSyntaxError At(std::string_view text, const Locator::Found& found, std::string reason) {
  JsonSyntaxError error;
  error.pointer = found.pointer;
  error.reason = std::move(reason);
  for (std::size_t i = 0; i < found.offset && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++error.line;
      error.column = 1;
    } else {
      ++error.column;
    }
  }
  return error;
}

}  // namespace

JsonSyntaxError SyntaxErrorAtByte(std::string_view text, std::size_t bytes_read,
                                  std::string reason) {
  // The last byte read, 0-based (text.size() when the text ran out).
  const std::size_t last = bytes_read == 0 ? 0 : bytes_read - 1;
  Locator locator(text);
  return At(text, locator.Find([last](const Token& token) { return token.end > last; }),
            std::move(reason));
}

JsonSyntaxError NumberOverflowError(std::string_view text) {
  Locator locator(text);
  const Locator::Found found = locator.Find([text](const Token& token) {
    return token.kind == TokenKind::kNumber && token.valid &&
           Overflows(text.substr(token.start, token.end - token.start));
  });
  if (found.token.empty()) return At(text, found, "a number does not fit a double");
  return At(text, found, "number " + std::string(found.token) + " does not fit a double");
}

}  // namespace detail
}  // namespace uamp::proto
