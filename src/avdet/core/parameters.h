// Named numeric parameters of an Options struct: one table per struct that
// feeds `--set NAME=VALUE`, `avdet tune`, the struct's IsValid, the
// command's --help and the parameter tables of docs/baselines.md, so that
// none of them can drift from the others.
//
// A table is an array of Parameter<Options>: a spec (name, type, range,
// unit, meaning) and the member it sets. Bind() pairs a table with one
// object; the functions below work on the bound parameters.
//
// Types and their rules (AssignParameter):
//   kReal     any finite value in the range;
//   kInteger  a finite value in the range with no fractional part (4.5 is
//             refused, never truncated; 4.0 and "4" are 4);
//   kBoolean  exactly 0 or 1.
// A range is [min, max], or (min, max] with min_exclusive. NaN and the
// infinities are refused for every type.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "avdet/core/error.h"  // Invalid, for the IsValid functions that use these tables

namespace avdet {

enum class ParameterType { kReal, kInteger, kBoolean };

struct ParameterSpec {
  std::string_view name;        // as written after --set
  ParameterType type = ParameterType::kReal;
  double min = 0;               // the smallest value (see min_exclusive)
  double max = 0;               // the largest value
  bool min_exclusive = false;   // true: min itself is refused
  std::string_view unit;        // "pixels", "grey levels", ""
  std::string_view doc;         // one sentence: what it changes
};

template <class Options>
struct Parameter {
  ParameterSpec spec;
  std::variant<double Options::*, int Options::*, bool Options::*> field;
};

// A parameter of one object.
struct BoundParameter {
  const ParameterSpec* spec = nullptr;
  std::variant<double*, int*, bool*> value;

  double Get() const;
};

template <class Options>
std::vector<BoundParameter> Bind(std::span<const Parameter<Options>> table, Options& options) {
  std::vector<BoundParameter> bound;
  for (const Parameter<Options>& p : table) {
    BoundParameter b;
    b.spec = &p.spec;
    std::visit([&](auto member) { b.value = &(options.*member); }, p.field);
    bound.push_back(b);
  }
  return bound;
}

// Reading only: the object is not modified through the result.
template <class Options>
std::vector<BoundParameter> Bind(std::span<const Parameter<Options>> table, const Options& options) {
  return Bind(table, const_cast<Options&>(options));
}

// The range as text: "[0, 255]", "(0, 1]", "an integer in [1, 1000000]", "0 or 1".
std::string DescribeRange(const ParameterSpec& spec);

// Sets the parameter to `value` after the checks of its type and range;
// returns "" or the problem ("blur: expected an integer in [0, 255], found 4.5").
std::string AssignParameter(const BoundParameter& parameter, double value);

// "" when the current value obeys the type and range, else the problem.
std::string CheckParameter(const BoundParameter& parameter);

// The parameter named `name`, or nullptr.
const BoundParameter* FindParameter(const std::vector<BoundParameter>& parameters, std::string_view name);

// The names, comma separated, for messages.
std::string ParameterNames(const std::vector<BoundParameter>& parameters);

// A Markdown table: parameter, default (the bound values), range, unit, meaning.
std::string ParameterTableMarkdown(const std::vector<BoundParameter>& parameters);

// Plain text for --help: one line per parameter.
std::string ParameterHelp(const std::vector<BoundParameter>& parameters);

}  // namespace avdet
