#include "avdet/core/parameters.h"

#include <cmath>
#include <cstdio>

namespace avdet {
namespace {

std::string Number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

std::string Problem(const ParameterSpec& spec, double value) {
  const std::string expected = spec.type == ParameterType::kBoolean ? "0 or 1"
                               : spec.type == ParameterType::kInteger ? "an integer in " + DescribeRange(spec)
                                                                     : "a number in " + DescribeRange(spec);
  return std::string(spec.name) + ": expected " + expected + ", found " + Number(value) +
         (std::isfinite(value) ? "" : " (not finite)");
}

bool Acceptable(const ParameterSpec& spec, double value) {
  if (!std::isfinite(value)) return false;
  switch (spec.type) {
    case ParameterType::kBoolean: return value == 0 || value == 1;
    case ParameterType::kInteger:
      if (value != std::floor(value)) return false;
      break;
    case ParameterType::kReal: break;
  }
  return (spec.min_exclusive ? value > spec.min : value >= spec.min) && value <= spec.max;
}

}  // namespace

double BoundParameter::Get() const {
  return std::visit([](auto* p) { return static_cast<double>(*p); }, value);
}

std::string DescribeRange(const ParameterSpec& spec) {
  if (spec.type == ParameterType::kBoolean) return "0 or 1";
  // Appended piece by piece: GCC 12 warns (-Wrestrict, wrongly) on a
  // literal + string&& here.
  std::string range(spec.min_exclusive ? "(" : "[");
  range += Number(spec.min);
  range += ", ";
  range += Number(spec.max);
  range += "]";
  return range;
}

std::string AssignParameter(const BoundParameter& parameter, double value) {
  if (!Acceptable(*parameter.spec, value)) return Problem(*parameter.spec, value);
  std::visit(
      [&](auto* p) {
        using T = std::remove_pointer_t<decltype(p)>;
        if constexpr (std::is_same_v<T, bool>) *p = value != 0;
        else *p = static_cast<T>(value);
      },
      parameter.value);
  return "";
}

std::string CheckParameter(const BoundParameter& parameter) {
  const double value = parameter.Get();
  return Acceptable(*parameter.spec, value) ? "" : Problem(*parameter.spec, value);
}

const BoundParameter* FindParameter(const std::vector<BoundParameter>& parameters, std::string_view name) {
  for (const BoundParameter& p : parameters) {
    if (p.spec->name == name) return &p;
  }
  return nullptr;
}

std::string ParameterNames(const std::vector<BoundParameter>& parameters) {
  std::string names;
  for (const BoundParameter& p : parameters) names += (names.empty() ? "" : ", ") + std::string(p.spec->name);
  return names;
}

std::string ParameterTableMarkdown(const std::vector<BoundParameter>& parameters) {
  std::string out = "| parameter | default | range | unit | meaning |\n|---|---|---|---|---|\n";
  for (const BoundParameter& p : parameters) {
    out += "| `" + std::string(p.spec->name) + "` | " + Number(p.Get()) + " | " +
           (p.spec->type == ParameterType::kInteger ? "integer " : "") + DescribeRange(*p.spec) + " | " +
           std::string(p.spec->unit) + " | " + std::string(p.spec->doc) + " |\n";
  }
  return out;
}

std::string ParameterHelp(const std::vector<BoundParameter>& parameters) {
  std::string out;
  for (const BoundParameter& p : parameters) {
    std::string line = "  ";
    line += p.spec->name;
    line += "=";
    line += Number(p.Get());
    if (line.size() < 24) line.resize(24, ' ');
    else line += ' ';
    out += line + (p.spec->type == ParameterType::kInteger ? "integer " : "") + DescribeRange(*p.spec);
    if (!p.spec->unit.empty()) out += " " + std::string(p.spec->unit);
    out += ": " + std::string(p.spec->doc) + "\n";
  }
  return out;
}

}  // namespace avdet
