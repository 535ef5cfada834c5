#include "avdet/io/yaml11_resolver.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <regex>
#include <string_view>
#include <vector>

namespace avdet {

// 128 bits, for integers past 64 bits before they are refused (GCC and
// Clang; __extension__ keeps -Wpedantic quiet).
__extension__ typedef unsigned __int128 Uint128;

// Python's repr() of a float: the shortest digits that round-trip, in
// positional notation for exponents -4..15, else d.ddde+XX.
std::string PythonFloatRepr(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x < 0 ? "-inf" : "inf";
  if (x == 0) return std::signbit(x) ? "-0.0" : "0.0";
  char buf[64];
  const auto end = std::to_chars(buf, buf + sizeof buf, std::fabs(x), std::chars_format::scientific).ptr;
  const std::string_view sci(buf, static_cast<size_t>(end - buf));
  const size_t e = sci.find('e');
  std::string digits;
  for (char c : sci.substr(0, e)) {
    if (c != '.') digits.push_back(c);
  }
  int exponent = 0;
  std::from_chars(sci.data() + e + 1 + (sci[e + 1] == '+' ? 1 : 0), sci.data() + sci.size(), exponent);
  const int point = exponent + 1;  // digits[0..point) before the point
  std::string out = x < 0 ? "-" : "";
  if (point <= -4 || point > 16) {
    out += digits.substr(0, 1);
    if (digits.size() > 1) out += "." + digits.substr(1);
    char exp_text[16];
    std::snprintf(exp_text, sizeof exp_text, "e%c%02d", exponent < 0 ? '-' : '+', std::abs(exponent));
    out += exp_text;
  } else if (point <= 0) {
    out += "0." + std::string(static_cast<size_t>(-point), '0') + digits;
  } else if (static_cast<size_t>(point) >= digits.size()) {
    out += digits + std::string(static_cast<size_t>(point) - digits.size(), '0') + ".0";
  } else {
    out += digits.substr(0, static_cast<size_t>(point)) + "." + digits.substr(static_cast<size_t>(point));
  }
  return out;
}

namespace {

// A date (and time) PyYAML's construct_yaml_timestamp accepts: Python's
// datetime ranges.
bool IsValidYaml11Timestamp(const std::smatch& m) {
  const auto number = [&](int group) { return std::atoi(m[group].str().c_str()); };
  const int year = number(1), month = number(2), day = number(3);
  if (year < 1 || month < 1 || month > 12 || day < 1) return false;
  static constexpr int kDays[] = {31, 29, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  const bool leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
  if (day > kDays[month - 1] || (month == 2 && day == 29 && !leap)) return false;
  if (!m[4].matched) return true;
  if (number(4) > 23 || number(5) > 59 || number(6) > 59) return false;
  return !m[8].matched || number(8) <= 23;
}

}  // namespace

Yaml11Value ResolveYaml11Plain(const std::string& text) {
  static const std::regex kBool("yes|Yes|YES|no|No|NO|true|True|TRUE|false|False|FALSE|on|On|ON|off|Off|OFF");
  static const std::regex kInt(
      "[-+]?0b[0-1_]+|[-+]?0[0-7_]+|[-+]?(?:0|[1-9][0-9_]*)|[-+]?0x[0-9a-fA-F_]+|[-+]?[1-9][0-9_]*(?::[0-5]?[0-9])+");
  static const std::regex kFloat(
      "[-+]?(?:[0-9][0-9_]*)\\.[0-9_]*(?:[eE][-+][0-9]+)?|\\.[0-9_]+(?:[eE][-+][0-9]+)?"
      "|[-+]?[0-9][0-9_]*(?::[0-5]?[0-9])+\\.[0-9_]*|[-+]?\\.(?:inf|Inf|INF)|\\.(?:nan|NaN|NAN)");
  static const std::regex kNull("~|null|Null|NULL|");
  static const std::regex kTimestamp(
      "([0-9]{4})-([0-9]{1,2})-([0-9]{1,2})"
      "(?:(?:[Tt]|[ ]+)([0-9]{1,2}):([0-9]{2}):([0-9]{2})(?:\\.[0-9]*)?(?:[ ]*(?:Z|([-+])([0-9]{1,2})(?::[0-9]{2})?))?)?");
  Yaml11Value value;
  value.text = text;
  // PyYAML's resolvers by first character: anything else is a string.
  if (!text.empty() && std::string_view("yYnNtTfFoO-+0123456789.~<=").find(text[0]) == std::string_view::npos) {
    return value;
  }
  // Only short scalars can be anything but a string; a long one of number
  // characters is refused rather than converted (std::regex recurses).
  if (text.size() > 256) {
    if (text.find_first_not_of("0123456789_:.+-eEbxabcdefABCDEF") == std::string::npos) {
      return {Yaml11Kind::kRefused, "a number too long to convert as PyYAML does", std::nullopt};
    }
    return value;
  }
  if (text == "<<" || text == "=") {
    return {Yaml11Kind::kRefused, "PyYAML's safe_load cannot read a plain " + text + "; quote it", std::nullopt};
  }
  if (std::regex_match(text, kNull)) return {Yaml11Kind::kNull, "None", std::nullopt};
  if (std::regex_match(text, kBool)) {
    const char c = text[0];
    const bool truth = c == 'y' || c == 'Y' || c == 't' || c == 'T' || text == "on" || text == "On" || text == "ON";
    return {Yaml11Kind::kBool, truth ? "True" : "False", std::nullopt};
  }
  std::string bare;  // without underscores and sign, as construct_yaml_int/float
  for (char c : text) {
    if (c != '_') bare.push_back(c);
  }
  const bool negative = !bare.empty() && bare[0] == '-';
  if (!bare.empty() && (bare[0] == '-' || bare[0] == '+')) bare.erase(0, 1);
  if (std::regex_match(text, kInt)) {
    Uint128 magnitude = 0;
    bool fits = true;
    const auto add_digits = [&](std::string_view digits, unsigned base, Uint128* out) {
      if (digits.empty()) return false;
      Uint128 v = 0;
      for (char c : digits) {
        const unsigned d = c >= 'a' ? static_cast<unsigned>(c - 'a' + 10)
                           : c >= 'A' ? static_cast<unsigned>(c - 'A' + 10)
                                      : static_cast<unsigned>(c - '0');
        v = v * base + d;
        if (v > (static_cast<Uint128>(1) << 64)) fits = false;
        if (!fits) return true;
      }
      *out = v;
      return true;
    };
    bool ok = true;
    std::string python;
    if (bare == "0") {
      magnitude = 0;
    } else if (bare.starts_with("0b")) {
      ok = add_digits(std::string_view(bare).substr(2), 2, &magnitude);
    } else if (bare.starts_with("0x")) {
      ok = add_digits(std::string_view(bare).substr(2), 16, &magnitude);
    } else if (bare[0] == '0') {
      ok = add_digits(bare, 8, &magnitude);
    } else if (bare.find(':') != std::string::npos) {
      size_t from = 0;
      while (fits) {
        const size_t to = bare.find(':', from);
        Uint128 part = 0;
        add_digits(std::string_view(bare).substr(from, to == std::string::npos ? std::string::npos : to - from), 10,
                   &part);
        magnitude = magnitude * 60 + part;
        if (magnitude > (static_cast<Uint128>(1) << 64)) fits = false;
        if (to == std::string::npos) break;
        from = to + 1;
      }
    } else {
      python = (negative ? "-" : "") + bare;  // decimal: the digits themselves
      if (bare.size() <= 18) {
        long long v = 0;
        std::from_chars(bare.data(), bare.data() + bare.size(), v);
        value.integer = negative ? -v : v;
      }
      return {Yaml11Kind::kInt, python, value.integer};
    }
    if (!ok) return {Yaml11Kind::kRefused, "PyYAML cannot convert " + text + " to an integer", std::nullopt};
    if (!fits) return {Yaml11Kind::kRefused, "an integer too large to convert as PyYAML does", std::nullopt};
    char digits[48];
    char* p = digits + sizeof digits;
    Uint128 m = magnitude;
    do {
      *--p = static_cast<char>('0' + static_cast<int>(m % 10));
      m /= 10;
    } while (m != 0);
    python = (negative && magnitude != 0 ? "-" : "") + std::string(p, digits + sizeof digits);
    if (magnitude < (static_cast<Uint128>(1) << 62)) {
      value.integer = static_cast<long long>(magnitude) * (negative ? -1 : 1);
    }
    return {Yaml11Kind::kInt, python, value.integer};
  }
  if (std::regex_match(text, kFloat)) {
    std::string lower = bare;
    for (char& c : lower) c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
    const auto python_float = [](const std::string& digits, double* out) {
      if (digits.empty()) return false;
      char* end = nullptr;
      *out = std::strtod(digits.c_str(), &end);
      return end == digits.c_str() + digits.size();
    };
    double x = 0;
    if (lower == ".inf") {
      x = HUGE_VAL;
    } else if (lower == ".nan") {
      x = std::nan("");
    } else if (lower.find(':') != std::string::npos) {
      std::vector<std::string> parts;
      size_t from = 0;
      for (;;) {
        const size_t to = lower.find(':', from);
        parts.push_back(lower.substr(from, to == std::string::npos ? std::string::npos : to - from));
        if (to == std::string::npos) break;
        from = to + 1;
      }
      double base = 1;
      for (size_t k = parts.size(); k-- > 0;) {
        double part = 0;
        if (!python_float(parts[k], &part)) {
          return {Yaml11Kind::kRefused, "PyYAML cannot convert " + text + " to a number", std::nullopt};
        }
        x += part * base;
        base *= 60;
      }
    } else if (!python_float(lower, &x)) {
      return {Yaml11Kind::kRefused, "PyYAML cannot convert " + text + " to a number", std::nullopt};
    }
    return {Yaml11Kind::kFloat, PythonFloatRepr(negative ? -x : x), std::nullopt};
  }
  if (std::smatch m; std::regex_match(text, m, kTimestamp)) {
    if (!IsValidYaml11Timestamp(m)) {
      return {Yaml11Kind::kRefused, "PyYAML reads " + text + " as a date and cannot convert it", std::nullopt};
    }
    const bool date_only = !m[4].matched && m[2].length() == 2 && m[3].length() == 2;
    if (!m[4].matched && !date_only) return value;  // 2020-1-1 matches only the long form: a string
    return {date_only ? Yaml11Kind::kDate : Yaml11Kind::kTimestamp, text, std::nullopt};
  }
  return value;
}

}  // namespace avdet
