#include "avdet/baselines/srp_phat.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include "avdet/core/error.h"
#include "avdet/io/json_document.h"

namespace avdet::baselines {

namespace {

using SrpPhatParameter = Parameter<SrpPhatOptions>;
using SrpType = ParameterType;
constexpr SrpPhatParameter kSrpPhatParameters[] = {
    {{"window", SrpType::kReal, 0.01, 10, false, "s", "seconds of audio per image"}, &SrpPhatOptions::window},
    {{"delay", SrpType::kReal, -5, 5, false, "s", "the snippet's centre after the image's time (the sound's travel)"},
     &SrpPhatOptions::delay},
    {{"fft", SrpType::kInteger, 16, 65536, false, "samples", "frame of the cross-spectra (even; Hann, hop fft / 2)"},
     &SrpPhatOptions::fft},
    {{"min_hz", SrpType::kReal, 0, 1e6, false, "Hz", "lowest frequency of the phase transform"}, &SrpPhatOptions::min_hz},
    {{"max_hz", SrpType::kReal, 0, 1e6, true, "Hz", "highest frequency of the phase transform"}, &SrpPhatOptions::max_hz},
    {{"interpolation", SrpType::kInteger, 1, 64, false, "", "zero-padding factor of the correlation (finer lags)"},
     &SrpPhatOptions::interpolation},
    {{"azimuth_step", SrpType::kReal, 0, 10, true, "degrees", "between candidate azimuths"},
     &SrpPhatOptions::azimuth_step},
    {{"speed_of_sound", SrpType::kReal, 1, 10000, false, "m/s", "speed of sound"}, &SrpPhatOptions::speed_of_sound},
    {{"threshold", SrpType::kReal, -1, 1, false, "", "least steered power (of 1) a peak needs to become a box"},
     &SrpPhatOptions::threshold},
    {{"relative", SrpType::kReal, 0, 1, false, "", "least share of the highest power on the circle a peak needs (drops sidelobes)"},
     &SrpPhatOptions::relative},
    {{"peak_width", SrpType::kReal, 0, 90, true, "degrees", "a peak exceeds every azimuth this far either side"},
     &SrpPhatOptions::peak_width},
    {{"max_peaks", SrpType::kInteger, 1, 100, false, "", "boxes per image at most"}, &SrpPhatOptions::max_peaks},
    {{"vehicle_length", SrpType::kReal, 0, 100, true, "m", "box width, with the road's geometry"},
     &SrpPhatOptions::vehicle_length},
    {{"vehicle_height", SrpType::kReal, 0, 100, true, "m", "box height above the road, with the road's geometry"},
     &SrpPhatOptions::vehicle_height},
    {{"band_top", SrpType::kReal, 0, 1, false, "", "box top, a share of the image height (no road geometry)"},
     &SrpPhatOptions::band_top},
    {{"band_bottom", SrpType::kReal, 0, 1, false, "", "box bottom, a share of the image height (no road geometry)"},
     &SrpPhatOptions::band_bottom},
    {{"box_width", SrpType::kReal, 0, 1, true, "", "box width, a share of the image width (no road geometry)"},
     &SrpPhatOptions::box_width},
};

using ArrayJson = nlohmann::ordered_json;

double NumberAt(const ArrayJson& object, const std::string& name, const std::string& file, const std::string& where) {
  if (!object.is_object() || !object.contains(name)) throw InputError(file, where + "." + name, "missing: expected a number");
  const ArrayJson& v = object[name];
  if (!v.is_number() || !std::isfinite(v.get<double>())) throw InputError(file, where + "." + name, "expected a finite number");
  return v.get<double>();
}

}  // namespace

std::span<const Parameter<SrpPhatOptions>> SrpPhatOptions::ParameterTable() { return kSrpPhatParameters; }

bool SrpPhatOptions::IsValid(std::string* error) const {
  for (const BoundParameter& p : Bind(ParameterTable(), *this)) {
    if (std::string problem = CheckParameter(p); !problem.empty()) return Invalid(error, "srp-phat " + problem);
  }
  if (fft % 2) return Invalid(error, "srp-phat fft: expected an even size, found " + std::to_string(fft));
  if (!(min_hz < max_hz)) return Invalid(error, "srp-phat min_hz: expected below max_hz");
  if (!(band_top < band_bottom)) return Invalid(error, "srp-phat band_top: expected above band_bottom (a smaller share)");
  return true;
}

ArrayGeometry ReadArrayGeometry(const std::string& path) {
  const ArrayJson doc = ReadJsonDocument(path, "microphone array");
  if (!doc.is_object()) throw InputError(path, "", "expected a JSON object with \"microphones\" and \"camera\"");
  ArrayGeometry g;
  g.path = path;
  if (!doc.contains("microphones")) throw InputError(path, "microphones", "missing: expected the microphones' positions");
  // scene.json: {"rest_positions_m": [...]}; a calibration file: the list itself.
  const ArrayJson* list = &doc["microphones"];
  std::string where = "microphones";
  if (list->is_object()) {
    if (!list->contains("rest_positions_m")) {
      throw InputError(path, "microphones.rest_positions_m", "missing: expected the microphones' positions");
    }
    list = &(*list)["rest_positions_m"];
    where = "microphones.rest_positions_m";
  }
  if (!list->is_array()) throw InputError(path, where, "expected an array of [x, y, z] positions in metres");
  if (list->size() > static_cast<size_t>(kMaxArrayMicrophones)) {
    throw InputError(path, where, "lists " + std::to_string(list->size()) + " microphones; at most " +
                                      std::to_string(kMaxArrayMicrophones));
  }
  for (size_t m = 0; m < list->size(); ++m) {
    const ArrayJson& p = (*list)[m];
    const std::string at = where + "[" + std::to_string(m) + "]";
    if (!p.is_array() || p.size() != 3 ||
        !std::all_of(p.begin(), p.end(), [](const ArrayJson& v) { return v.is_number() && std::isfinite(v.get<double>()); })) {
      throw InputError(path, at, "expected [x, y, z]: three finite numbers (metres, camera coordinates)");
    }
    g.microphones.emplace_back(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
    for (size_t k = 0; k < m; ++k) {
      if (cv::norm(g.microphones[k] - g.microphones[m]) < 1e-6) {
        throw InputError(path, at, "lies where microphone " + std::to_string(k) + " is; each needs its own place");
      }
    }
  }
  if (g.microphones.size() < 2) {
    throw InputError(path, where, "lists " + std::to_string(g.microphones.size()) +
                                      " microphone(s); SRP-PHAT needs at least two (a pair's time difference)");
  }
  if (!doc.contains("camera") || !doc["camera"].is_object()) {
    throw InputError(path, "camera", "missing: expected {\"focal_px\", \"cx\", \"cy\", \"width\", \"height\"}");
  }
  const ArrayJson& camera = doc["camera"];
  g.focal = NumberAt(camera, "focal_px", path, "camera");
  g.cx = NumberAt(camera, "cx", path, "camera");
  g.cy = NumberAt(camera, "cy", path, "camera");
  const double width = NumberAt(camera, "width", path, "camera"), height = NumberAt(camera, "height", path, "camera");
  if (!(g.focal > 0)) throw InputError(path, "camera.focal_px", "expected a positive focal length in pixels");
  if (!(width >= 1 && height >= 1 && width <= 1e6 && height <= 1e6 && width == std::floor(width) && height == std::floor(height))) {
    throw InputError(path, "camera", "expected a width and height of whole pixels, 1 to 1000000");
  }
  g.width = static_cast<int>(width);
  g.height = static_cast<int>(height);
  // The road: scene.json's camera.height_above_road_m with road.near/far_lane_z_m;
  // a calibration file's road.camera_height_m with road.lane_depths_m.
  if (doc.contains("road")) {
    const ArrayJson& road = doc["road"];
    if (!road.is_object()) throw InputError(path, "road", "expected an object");
    g.camera_height = road.contains("camera_height_m") ? NumberAt(road, "camera_height_m", path, "road")
                                                        : NumberAt(camera, "height_above_road_m", path, "camera");
    if (road.contains("lane_depths_m")) {
      const ArrayJson& lanes = road["lane_depths_m"];
      if (!lanes.is_array() || lanes.empty()) throw InputError(path, "road.lane_depths_m", "expected an array of depths in metres");
      for (size_t k = 0; k < lanes.size(); ++k) {
        if (!lanes[k].is_number()) throw InputError(path, "road.lane_depths_m[" + std::to_string(k) + "]", "expected a number");
        g.lane_depths.push_back(lanes[k].get<double>());
      }
    } else {
      g.lane_depths = {NumberAt(road, "near_lane_z_m", path, "road"), NumberAt(road, "far_lane_z_m", path, "road")};
    }
    for (size_t k = 0; k < g.lane_depths.size(); ++k) {
      if (!(g.lane_depths[k] > 0 && std::isfinite(g.lane_depths[k]))) {
        throw InputError(path, "road", "a lane depth of " + std::to_string(g.lane_depths[k]) + " m: expected in front of the camera (> 0)");
      }
    }
    if (!(g.camera_height > 0)) throw InputError(path, "road", "expected the camera's height above the road, > 0 m");
    g.has_road = true;
  }
  return g;
}

double AzimuthColumn(double azimuth, const ArrayGeometry& geometry) {
  return geometry.cx + geometry.focal * std::tan(azimuth * std::numbers::pi / 180);
}

double RefinedPeakAzimuth(const std::vector<double>& azimuth, const std::vector<double>& power, size_t at) {
  const size_t n = power.size();
  if (n < 3) return azimuth[at];
  const double left = power[(at + n - 1) % n], mid = power[at], right = power[(at + 1) % n];
  const double curvature = left - 2 * mid + right;
  const double step = azimuth.size() > 1 ? azimuth[1] - azimuth[0] : 0;
  if (!(curvature < 0)) return azimuth[at];
  const double shift = std::clamp(0.5 * (left - right) / curvature, -0.5, 0.5);
  return azimuth[at] + shift * step;
}

std::vector<Detection> SrpPhatBoxes(const std::vector<double>& azimuth, const std::vector<double>& power,
                                    const ArrayGeometry& g, const SrpPhatOptions& options) {
  const size_t n = power.size();
  if (n < 3 || azimuth.size() != n) return {};
  const double step = azimuth[1] - azimuth[0];
  const size_t reach = std::max<size_t>(1, static_cast<size_t>(std::ceil(options.peak_width / step)));
  // Rows and width of a box.
  double top, bottom, width;
  if (g.has_road) {
    const double nearest = *std::min_element(g.lane_depths.begin(), g.lane_depths.end());
    const double mean = std::accumulate(g.lane_depths.begin(), g.lane_depths.end(), 0.0) / static_cast<double>(g.lane_depths.size());
    top = g.cy + g.focal * (g.camera_height - options.vehicle_height) / nearest;
    bottom = g.cy + g.focal * g.camera_height / nearest;
    width = g.focal * options.vehicle_length / mean;
  } else {
    top = options.band_top * g.height;
    bottom = options.band_bottom * g.height;
    width = options.box_width * g.width;
  }
  top = std::clamp(top, 0.0, static_cast<double>(g.height));
  bottom = std::clamp(bottom, 0.0, static_cast<double>(g.height));
  if (bottom - top < 1) return {};
  struct Peak {
    double column, score;
  };
  const double highest = *std::max_element(power.begin(), power.end());
  std::vector<Peak> peaks;
  for (size_t a = 0; a < n; ++a) {
    if (!(power[a] >= options.threshold) || !(power[a] > 0) || !(power[a] >= options.relative * highest)) continue;
    bool maximum = true;
    for (size_t d = 1; d <= reach && maximum && d < n; ++d) {
      // Ties: the first of a plateau is the peak.
      maximum = power[a] >= power[(a + d) % n] && power[a] > power[(a + n - d) % n];
    }
    if (!maximum) continue;
    const double refined = RefinedPeakAzimuth(azimuth, power, a);
    if (!(std::fabs(refined) < 90)) continue;
    const double column = AzimuthColumn(refined, g);
    if (!(column >= 0 && column < g.width)) continue;
    peaks.push_back({column, std::min(1.0, power[a])});
  }
  std::stable_sort(peaks.begin(), peaks.end(), [](const Peak& x, const Peak& y) { return x.score > y.score; });
  std::vector<Detection> boxes;
  std::vector<double> kept;
  for (const Peak& p : peaks) {
    if (static_cast<int>(boxes.size()) >= options.max_peaks) break;
    if (std::any_of(kept.begin(), kept.end(), [&](double c) { return std::fabs(c - p.column) < width; })) continue;
    kept.push_back(p.column);
    const double x0 = std::clamp(p.column - width / 2, 0.0, static_cast<double>(g.width));
    const double x1 = std::clamp(p.column + width / 2, 0.0, static_cast<double>(g.width));
    boxes.push_back(Detection{Box{x0, top, x1 - x0, bottom - top}, p.score});
  }
  return boxes;
}

}  // namespace avdet::baselines
