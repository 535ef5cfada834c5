#include "avdet/io/baseline_preset.h"

#include <nlohmann/json.hpp>

#include <cmath>

#include "avdet/core/error.h"
#include "avdet/io/json_document.h"
#include "avdet/io/json_text.h"

namespace avdet {

using Json = nlohmann::ordered_json;

BaselinePreset ReadBaselinePreset(const std::string& path) {
  const Json j = ReadJsonDocument(path, "a baseline preset");
  if (!j.is_object()) throw InputError(path, "", "expected a JSON object (a baseline preset)");
  const auto version = j.find("avdet_preset");
  if (version == j.end() || !version->is_number_integer() || version->get<int64_t>() != 1) {
    throw InputError(path, "avdet_preset", "expected 1 (the preset format's version)");
  }
  BaselinePreset preset;
  preset.path = path;
  preset.baseline = StringMember(j, "baseline", path, "");
  if (preset.baseline.empty()) throw InputError(path, "baseline", "expected the baseline's name");
  const auto parameters = j.find("parameters");
  if (parameters == j.end() || !parameters->is_object()) {
    throw InputError(path, "parameters", "expected an object of parameter names and numbers");
  }
  for (auto it = parameters->begin(); it != parameters->end(); ++it) {
    if (!it.value().is_number() || !std::isfinite(it.value().get<double>())) {
      throw InputError(path, "parameters." + it.key(), "expected a finite number");
    }
    preset.parameters.emplace_back(it.key(), it.value().get<double>());
  }
  return preset;
}

std::string BaselinePresetJson(const BaselinePreset& preset) {
  Json j;
  j["avdet_preset"] = 1;
  j["baseline"] = preset.baseline;
  Json parameters = Json::object();
  for (const auto& [name, value] : preset.parameters) parameters[name] = value;
  j["parameters"] = parameters;
  if (!preset.tuned_text.empty() || !preset.tuned_numbers.empty()) {
    Json tuned = Json::object();
    for (const auto& [name, text] : preset.tuned_text) tuned[name] = text;
    for (const auto& [name, number] : preset.tuned_numbers) tuned[name] = number ? Json(*number) : Json(nullptr);
    j["tuned"] = tuned;
  }
  return JsonText(j, 1) + "\n";
}

}  // namespace avdet
