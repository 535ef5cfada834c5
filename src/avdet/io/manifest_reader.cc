#include "avdet/io/manifest_reader.h"

#include <nlohmann/json.hpp>

#include <cctype>
#include <filesystem>
#include <set>

#include "avdet/core/error.h"
#include "avdet/io/json_document.h"

namespace avdet {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

std::string Resolve(const std::string& manifest, const std::string& p) {
  if (p.empty() || fs::path(p).is_absolute()) return p;
  return (fs::path(manifest).parent_path() / p).string();
}

}  // namespace

std::optional<double> ManifestApThreshold(const std::string& metric) {
  if (metric.rfind("AP@", 0) != 0) return std::nullopt;
  const std::string text = metric.substr(3);
  if (text.empty() || std::isspace(static_cast<unsigned char>(text[0]))) return std::nullopt;
  double t = 0;
  size_t used = 0;
  try {
    t = std::stod(text, &used);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (used != text.size() || !(t > 0 && t <= 1)) return std::nullopt;
  return t;
}

Manifest ReadManifest(const std::string& path) {
  const Json j = ReadJsonDocument(path, "an experiment manifest");
  auto fail = [&](const std::string& where, const std::string& what) { throw InputError(path, where, what); };
  if (!j.is_object()) fail("$", "expected an object");
  Manifest m;
  m.path = path;
  if (!j.contains("ground_truth") || !j["ground_truth"].is_string() || j["ground_truth"].get<std::string>().empty()) {
    fail("ground_truth", "expected a path");
  }
  m.ground_truth = Resolve(path, j["ground_truth"].get<std::string>());
  m.splits_file = Resolve(path, StringMember(j, "splits", path, ""));
  if (j.contains("table")) {
    if (!j["table"].is_string() || (j["table"] != "teacher" && j["table"] != "student")) fail("table", "expected \"teacher\" or \"student\"");
    m.table = j["table"].get<std::string>();
  }
  if (j.contains("columns")) {
    const Json& c = j["columns"];
    if (!c.is_object()) fail("columns", "expected {\"splits\": [...], \"metrics\": [...]}");
    for (const char* key : {"splits", "metrics"}) {
      if (!c.contains(key)) continue;
      if (!c[key].is_array()) fail(std::string("columns.") + key, "expected an array of names");
      for (size_t i = 0; i < c[key].size(); ++i) {
        const Json& v = c[key][i];
        const std::string at = std::string("columns.") + key + "[" + std::to_string(i) + "]";
        if (!v.is_string()) fail(at, "expected a name");
        const std::string name = v.get<std::string>();
        if (std::string(key) == "metrics" && name != "CD" && !ManifestApThreshold(name)) {
          fail(at, "expected CD or AP@<t> with t in (0, 1], found \"" + PrintableText(name) + "\"");
        }
        (std::string(key) == "splits" ? m.splits : m.metrics).push_back(name);
      }
    }
  }
  if (!j.contains("rows") || !j["rows"].is_array()) fail("rows", "expected an array of rows");
  for (size_t i = 0; i < j["rows"].size(); ++i) {
    const Json& r = j["rows"][i];
    const std::string at = "rows[" + std::to_string(i) + "]";
    if (!r.is_object() || !r.contains("name") || !r["name"].is_string()) fail(at, "expected {\"name\": ...}");
    ManifestRow row;
    row.name = r["name"].get<std::string>();
    if (r.contains("group")) {
      const std::string g = StringMember(r, "group", path, at);
      static const std::set<std::string> groups = {"baseline", "oracle", "self-supervised", "student"};
      if (!groups.count(g)) fail(at + ".group", "expected baseline, oracle, self-supervised or student");
      row.group = g;
    }
    row.published = StringMember(r, "published", path, at);
    if (r.contains("predictions")) {
      const Json& p = r["predictions"];
      if (p.is_string()) {
        if (p.get<std::string>().empty()) fail(at + ".predictions", "expected a path, found an empty string");
        row.predictions["*"] = Resolve(path, p.get<std::string>());
      } else if (p.is_object()) {
        for (const auto& [split, file] : p.items()) {
          if (!file.is_string() || file.get<std::string>().empty()) fail(at + ".predictions." + split, "expected a path");
          row.predictions[split] = Resolve(path, file.get<std::string>());
        }
      } else {
        fail(at + ".predictions", "expected a path or {split: path}");
      }
    }
    row.heatmaps = Resolve(path, StringMember(r, "heatmaps", path, at));
    row.baseline = StringMember(r, "baseline", path, at);
    row.preset = Resolve(path, StringMember(r, "preset", path, at));
    if (r.contains("camera_motion")) {
      if (!r["camera_motion"].is_boolean()) fail(at + ".camera_motion", "expected true or false");
      row.camera_motion = r["camera_motion"].get<bool>();
    }
    if (!row.baseline.empty() && (!row.predictions.empty() || !row.heatmaps.empty())) {
      fail(at, "expected a baseline row or predictions (heatmaps), not both");
    }
    if (row.baseline.empty() && (!row.preset.empty() || row.camera_motion)) {
      fail(at + (row.preset.empty() ? ".camera_motion" : ".preset"), "belongs to a baseline row (\"baseline\": NAME)");
    }
    m.rows.push_back(row);
  }
  if (j.contains("frames")) {
    const Json& f = j["frames"];
    if (!f.is_object()) fail("frames", "expected {\"dataset\" | \"frames\" | \"video\": path, \"fps\": n}");
    m.frames.dataset = Resolve(path, StringMember(f, "dataset", path, "frames"));
    m.frames.frames = Resolve(path, StringMember(f, "frames", path, "frames"));
    m.frames.video = Resolve(path, StringMember(f, "video", path, "frames"));
    if (!m.frames.dataset.empty() + !m.frames.frames.empty() + !m.frames.video.empty() != 1) {
      fail("frames", "expected exactly one of dataset, frames and video");
    }
    if (f.contains("fps")) {
      if (!f["fps"].is_number() || !(f["fps"].get<double>() > 0 && f["fps"].get<double>() <= 1e6)) {
        fail("frames.fps", "expected a frame rate in (0, 1000000]");
      }
      m.frames.fps = f["fps"].get<double>();
    }
  }
  for (size_t i = 0; i < m.rows.size(); ++i) {
    if (!m.rows[i].baseline.empty() && m.frames.dataset.empty() && m.frames.frames.empty() && m.frames.video.empty()) {
      fail("rows[" + std::to_string(i) + "].baseline", "a baseline row needs the manifest's \"frames\"");
    }
  }
  return m;
}

}  // namespace avdet
