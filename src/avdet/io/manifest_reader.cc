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
  // A row's (or a seed run's) "predictions": a path or {split: path}.
  const auto Predictions = [&](const Json& r, const std::string& at) {
    std::map<std::string, std::string> predictions;
    if (!r.contains("predictions")) return predictions;
    const Json& p = r["predictions"];
    if (p.is_string()) {
      if (p.get<std::string>().empty()) fail(at + ".predictions", "expected a path, found an empty string");
      predictions["*"] = Resolve(path, p.get<std::string>());
    } else if (p.is_object()) {
      for (const auto& [split, file] : p.items()) {
        if (!file.is_string() || file.get<std::string>().empty()) fail(at + ".predictions." + split, "expected a path");
        predictions[split] = Resolve(path, file.get<std::string>());
      }
    } else {
      fail(at + ".predictions", "expected a path or {split: path}");
    }
    return predictions;
  };
  const auto Seed = [&](const Json& v, const std::string& at) {
    if (!v.is_number_integer() || (v.is_number_unsigned() ? v.get<uint64_t>() > (uint64_t{1} << 63) - 1 : v.get<int64_t>() < 0)) {
      fail(at, "expected a seed, an integer in [0, 2^63)");
    }
    return v.is_number_unsigned() ? v.get<uint64_t>() : static_cast<uint64_t>(v.get<int64_t>());
  };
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
    row.predictions = Predictions(r, at);
    row.heatmaps = Resolve(path, StringMember(r, "heatmaps", path, at));
    row.baseline = StringMember(r, "baseline", path, at);
    row.preset = Resolve(path, StringMember(r, "preset", path, at));
    if (r.contains("camera_motion")) {
      const Json& m = r["camera_motion"];
      if (m.is_boolean()) {
        row.camera_motion = m.get<bool>() ? "on" : "off";
      } else if (m.is_string() && (m == "auto" || m == "on" || m == "off")) {
        row.camera_motion = m.get<std::string>();
      } else {
        fail(at + ".camera_motion", "expected \"auto\", \"on\", \"off\", true (on) or false (off)");
      }
    }
    if (!row.baseline.empty() && (!row.predictions.empty() || !row.heatmaps.empty())) {
      fail(at, "expected a baseline row or predictions (heatmaps), not both");
    }
    if (row.baseline.empty() && (!row.preset.empty() || !row.camera_motion.empty())) {
      fail(at + (row.preset.empty() ? ".camera_motion" : ".preset"), "belongs to a baseline row (\"baseline\": NAME)");
    }
    if (r.contains("seed")) row.seed = Seed(r["seed"], at + ".seed");
    if (r.contains("seeds")) {
      const Json& runs = r["seeds"];
      if (!row.baseline.empty()) fail(at + ".seeds", "a baseline row has no seeds (it is run here, the same every time)");
      if (!runs.is_array()) fail(at + ".seeds", "expected an array of {\"seed\": n, \"predictions\" or \"heatmaps\": path}");
      if (!row.seed) fail(at + ".seed", "a row with \"seeds\" names the seed of its own predictions");
      if (row.predictions.empty() && row.heatmaps.empty()) fail(at, "a row with \"seeds\" has predictions or heatmaps of its own");
      if (runs.size() + 1 > kMaxManifestSeeds) {
        fail(at + ".seeds", "at most " + std::to_string(kMaxManifestSeeds) + " seeds in a row, found " + std::to_string(runs.size() + 1));
      }
      std::set<uint64_t> seen = {*row.seed};
      for (size_t k = 0; k < runs.size(); ++k) {
        const Json& s = runs[k];
        const std::string sat = at + ".seeds[" + std::to_string(k) + "]";
        if (!s.is_object() || !s.contains("seed")) fail(sat, "expected {\"seed\": n, \"predictions\" or \"heatmaps\": path}");
        for (const auto& [key, value] : s.items()) {
          (void)value;
          if (key != "seed" && key != "predictions" && key != "heatmaps") {
            fail(sat + "." + key, "unknown key: a seed run has seed, predictions and heatmaps");
          }
        }
        ManifestSeedRun run;
        run.seed = Seed(s["seed"], sat + ".seed");
        if (!seen.insert(run.seed).second) fail(sat + ".seed", "seed " + std::to_string(run.seed) + " is given twice in the row");
        run.predictions = Predictions(s, sat);
        run.heatmaps = Resolve(path, StringMember(s, "heatmaps", path, sat));
        if (run.predictions.empty() && run.heatmaps.empty()) fail(sat, "expected predictions or heatmaps");
        row.seeds.push_back(std::move(run));
      }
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
