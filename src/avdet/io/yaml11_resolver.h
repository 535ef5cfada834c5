// PyYAML's implicit resolution of a plain scalar (YAML 1.1, as
// yaml.safe_load reads data.yaml): its resolver table (bool, int, float,
// null, timestamp, merge, value) and what SafeConstructor makes of the text,
// as Python's str() writes the value. Used by io/data_yaml.
#pragma once

#include <optional>
#include <string>

namespace avdet {

// What PyYAML's SafeLoader makes of a plain (unquoted, untagged) scalar: its
// implicit resolvers (bool, int, float, null, timestamp, merge, value), and
// Python's str() of the value.
enum class Yaml11Kind { kStr, kInt, kFloat, kBool, kNull, kDate, kTimestamp, kRefused };

struct Yaml11Value {
  Yaml11Kind kind = Yaml11Kind::kStr;
  std::string text;           // str(value); for kRefused, why
  std::optional<long long> integer;  // a kInt's value, where it fits
};

// Python's repr() of a float: the shortest digits that round-trip, in
// positional notation for exponents -4..15, else d.ddde+XX.
std::string PythonFloatRepr(double x);

// The value of the plain scalar `text`: kStr for anything no implicit
// resolver matches; kRefused (with why) for what PyYAML cannot construct or
// avdet does not convert (an invalid date, << and =, numbers too long).
Yaml11Value ResolveYaml11Plain(const std::string& text);

}  // namespace avdet
