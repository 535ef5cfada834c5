// Names (rows, splits, classes, legend entries) as text of the report's
// markup, so that a file parses or compiles whatever bytes a name holds;
// every Markdown and LaTeX writer of report/ (and the pgfplots code) goes
// through these. CSV is csv.h's.
//
// MarkdownCell: the text of one GitHub-flavoured Markdown table cell (or of
// a list item): a backslash before every ASCII character that means
// something inline or to the table (\ | ` * _ [ ] < > & ~), a line break
// (CR LF, LF or CR) as <br>, any other control character as a space. A cell
// never splits, never starts a code span, a link, emphasis or HTML.
//
// LatexText: the text of a name in a LaTeX document (pdflatex's default
// OT1 or T1 encoding, also XeLaTeX and LuaLaTeX), in any argument or cell:
// \ { } $ & # ^ _ % ~ < > | as text commands or escapes, " as {\string"}
// (never a babel shorthand), [ ] * in braces
// (so that a name after \\ or \midrule is no optional argument), control
// characters (line breaks too) as spaces, the accented Latin letters and
// signs pdflatex sets in OT1 as they are (LatexPassedThrough), every other
// code point as \avdetUnicode{<character>}{<hex>} and a byte that is not
// UTF-8 as {?}. A file that holds \avdetUnicode starts with
// kLatexUnicodeDefault, which prints "U+03B1"; a paper whose set-up can
// typeset the characters defines \newcommand\avdetUnicode[2]{#1} first.
//
// LatexComment: the text of a `%` comment: control characters as spaces
// (a line break would end the comment).
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

namespace avdet {

inline std::string MarkdownCell(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\r' || c == '\n') {
      if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
      out += "<br>";
    } else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      out += ' ';
    } else {
      if (std::string_view("\\|`*_[]<>&~").find(c) != std::string_view::npos) out += '\\';
      out += c;
    }
  }
  return out;
}

inline constexpr const char* kLatexUnicodeDefault = "\\providecommand\\avdetUnicode[2]{U+#2}%\n";

// Code points pdflatex typesets in the default OT1 encoding (and in T1)
// through its utf8 input encoding, checked one by one: the Latin-1 letters
// and signs, and Latin Extended-A's letters.
inline bool LatexPassedThrough(uint32_t cp) {
  if (cp >= 0xA0 && cp <= 0x17F) {
    // Latin-1 and Latin Extended-A code points OT1 has no glyph or command for.
    static constexpr uint32_t kMissing[] = {0xAB,  0xBB,  0xD0,  0xDE,  0xF0,  0xFE,  0x104, 0x105, 0x110,
                                            0x111, 0x118, 0x119, 0x126, 0x127, 0x12E, 0x12F, 0x138, 0x13F,
                                            0x140, 0x149, 0x14A, 0x14B, 0x166, 0x167, 0x172, 0x173, 0x17F};
    for (uint32_t m : kMissing) {
      if (cp == m) return false;
    }
    return true;
  }
  return false;
}

inline std::string LatexText(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (size_t i = 0; i < text.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c < 0x80) {
      switch (c) {
        case '\\': out += "\\textbackslash{}"; break;
        case '^': out += "\\textasciicircum{}"; break;
        case '~': out += "\\textasciitilde{}"; break;
        case '<': out += "\\textless{}"; break;
        case '>': out += "\\textgreater{}"; break;
        case '|': out += "\\textbar{}"; break;
        case '"': out += "{\\string\"}"; break;
        case '{': case '}': case '$': case '&': case '#': case '_': case '%':
          out += '\\';
          out += static_cast<char>(c);
          break;
        case '[': case ']': case '*':
          out += '{';
          out += static_cast<char>(c);
          out += '}';
          break;
        default:
          out += c < 0x20 || c == 0x7f ? ' ' : static_cast<char>(c);
      }
      continue;
    }
    // One UTF-8 sequence: its length from the lead byte, continuation bytes
    // 10xxxxxx, the shortest form, no surrogates, at most U+10FFFF.
    const size_t n = c >= 0xF0 && c <= 0xF4 ? 4 : c >= 0xE0 ? (c <= 0xEF ? 3 : 0) : c >= 0xC2 ? 2 : 0;
    uint32_t cp = n == 4 ? c & 0x07u : n == 3 ? c & 0x0Fu : c & 0x1Fu;
    bool valid = n > 0 && i + n <= text.size();
    for (size_t k = 1; valid && k < n; ++k) {
      const unsigned char b = static_cast<unsigned char>(text[i + k]);
      valid = (b & 0xC0) == 0x80;
      cp = (cp << 6) | (b & 0x3Fu);
    }
    valid = valid && !(n == 3 && cp < 0x800) && !(n == 4 && (cp < 0x10000 || cp > 0x10FFFF)) &&
            !(cp >= 0xD800 && cp <= 0xDFFF);
    if (!valid) {
      out += "{?}";
      continue;
    }
    const std::string_view bytes = text.substr(i, n);
    i += n - 1;
    if (LatexPassedThrough(cp)) {
      out += bytes;
    } else {
      char hex[16];
      std::snprintf(hex, sizeof hex, "%04X", static_cast<unsigned>(cp));
      out.append("\\avdetUnicode{").append(bytes).append("}{").append(hex).append("}");
    }
  }
  return out;
}

inline std::string LatexComment(std::string_view text) {
  std::string out(text);
  for (char& c : out) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = ' ';
  }
  return out;
}

// `tex` with kLatexUnicodeDefault before it when it uses \avdetUnicode.
inline std::string WithLatexUnicodeDefault(std::string tex) {
  if (tex.find("\\avdetUnicode{") == std::string::npos) return tex;
  return kLatexUnicodeDefault + tex;
}

}  // namespace avdet
