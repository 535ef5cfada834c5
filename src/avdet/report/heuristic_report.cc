#include "avdet/report/heuristic_report.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "avdet/io/json_text.h"
#include "avdet/report/csv.h"

namespace avdet {
namespace {

using Json = nlohmann::ordered_json;

Json OrNull(const std::optional<double>& v) { return v ? Json(*v) : Json(nullptr); }

std::string Percent(const std::optional<double>& v) {
  if (!v) return "n/a";
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.1f%%", 100 * *v);
  return buf;
}

Json PrecisionJson(const HeuristicPrecision& p) {
  return {{"positive", OrNull(p.positive)}, {"negative", OrNull(p.negative)}, {"overall", OrNull(p.overall)},
          {"positive_correct", p.positive_correct}, {"positive_total", p.positive_total},
          {"negative_correct", p.negative_correct}, {"negative_total", p.negative_total}};
}

// One line of snprintf output of any length.
template <class... Args>
std::string Format(const char* format, Args... args) {
  const int n = std::snprintf(nullptr, 0, format, args...);
  std::string out(static_cast<size_t>(std::max(0, n)), '\0');
  std::snprintf(out.data(), out.size() + 1, format, args...);
  return out;
}

std::string OptionalCell(const std::optional<double>& v) { return v ? std::to_string(*v) : ""; }

}  // namespace

std::string SnrText(const std::optional<double>& snr_db) { return snr_db ? std::to_string(*snr_db) : "none"; }

std::string HeuristicCsv(const RecordingHeuristic& r) {
  std::string csv = "image,time_s,volume,volume_ratio,label\n";
  for (size_t i = 0; i < r.ratio.size(); ++i) {
    csv += CsvField(r.image_names[i]) + Format(",%.6f,%.9g,%.9g,%s\n", r.times_s[i], r.volumes.volume[i], r.ratio[i],
                  std::string(HeuristicLabelName(r.classification.labels[i])).c_str());
  }
  return csv;
}

PlotSpec VolumePlot(const RecordingHeuristic& r) {
  PlotSpec plot;
  plot.title = r.name + ": channel-averaged volume over its maximum magnitude";
  plot.x_label = "Timestep";
  plot.y_label = "V/V#d0#u";
  plot.x_min = 0;
  plot.x_max = static_cast<double>(std::max<size_t>(1, r.ratio.size()));
  double top = 0;
  PlotSeries series{"V/V0", {}, {}, 0, 0, 255};
  for (size_t i = 0; i < r.ratio.size(); ++i) {
    series.x.push_back(static_cast<double>(i + 1));
    series.y.push_back(r.ratio[i]);
    top = std::max(top, r.ratio[i]);
  }
  plot.y_max = top > 0 ? top * 1.15 : 1.0;
  plot.series.push_back(series);
  plot.legend = false;
  if (r.classification.positive_threshold) plot.hlines.push_back({*r.classification.positive_threshold, "Positive"});
  if (r.classification.negative_threshold) plot.hlines.push_back({*r.classification.negative_threshold, "Negative"});
  return plot;
}

std::string HeuristicJson(const HeuristicJobResult& result, const AudioInputOptions& input) {
  Json recordings = Json::array();
  for (const RecordingHeuristic& r : result.recordings) {
    Json images = Json::array();
    for (size_t i = 0; i < r.ratio.size(); ++i) {
      images.push_back({{"image", r.image_names[i]}, {"time_s", r.times_s[i]}, {"volume", r.volumes.volume[i]},
                        {"volume_ratio", r.ratio[i]}, {"label", HeuristicLabelName(r.classification.labels[i])}});
    }
    recordings.push_back({{"name", r.name}, {"audio", r.audio_path}, {"images", r.ratio.size()},
                          {"max_magnitude", r.volumes.max_magnitude},
                          {"positive_threshold", OrNull(r.classification.positive_threshold)},
                          {"negative_threshold", OrNull(r.classification.negative_threshold)},
                          {"num_positive", r.classification.num_positive},
                          {"num_negative", r.classification.num_negative},
                          {"precision", r.precision ? PrecisionJson(*r.precision) : Json(nullptr)},
                          {"per_image", images}});
  }
  const Json summary = {{"options", {{"window_s", input.volume.window_s},
                                     {"measure", VolumeMeasureName(input.volume.measure)},
                                     {"positive_fraction", input.heuristic.positive_fraction},
                                     {"negative_fraction", input.heuristic.negative_fraction},
                                     {"tie_rule", "ties at a boundary go to the earlier image"}}},
                        {"overall", result.overall ? PrecisionJson(*result.overall) : Json(nullptr)},
                        {"recordings", recordings}};
  return JsonText(summary, 1);
}

std::string RenderHeuristicTable(const HeuristicJobResult& result) {
  std::string out = Format("%-22s %7s %9s %9s %9s %9s\n", "recording", "images", "V0", "positive", "negative", "overall");
  for (const RecordingHeuristic& r : result.recordings) {
    out += Format("%-22s %7zu %9.4f %9s %9s %9s\n", r.name.c_str(), r.ratio.size(), r.volumes.max_magnitude,
                  r.precision ? Percent(r.precision->positive).c_str() : "-",
                  r.precision ? Percent(r.precision->negative).c_str() : "-",
                  r.precision ? Percent(r.precision->overall).c_str() : "-");
  }
  if (result.overall) {
    out += Format("%-22s %7s %9s %9s %9s %9s\n", "all", "", "", Percent(result.overall->positive).c_str(),
                  Percent(result.overall->negative).c_str(), Percent(result.overall->overall).c_str());
  }
  return out;
}

std::string SnrSweepCsv(const SnrSweepJobResult& result) {
  std::string csv = "snr_db,seeds,precision_mean,precision_std,positive_mean,negative_mean,ap_at_0.1\n";
  for (size_t i = 0; i < result.points.size(); ++i) {
    const SweepPoint& p = result.points[i];
    csv += SnrText(p.snr_db) + "," + std::to_string(p.per_seed.size()) + "," + OptionalCell(p.mean) + "," + OptionalCell(p.stddev) +
           "," + OptionalCell(p.positive_mean) + "," + OptionalCell(p.negative_mean) + "," +
           OptionalCell(result.ap[i]) + "\n";
  }
  return csv;
}

std::string SnrSweepJson(const SnrSweepJobResult& result, const SnrSweepJobOptions& options) {
  Json rows = Json::array();
  for (size_t i = 0; i < result.points.size(); ++i) {
    const SweepPoint& p = result.points[i];
    Json seeds = Json::array();
    for (const HeuristicPrecision& h : p.per_seed) seeds.push_back(PrecisionJson(h));
    rows.push_back({{"snr_db", p.snr_db ? Json(*p.snr_db) : Json("none")}, {"precision_mean", OrNull(p.mean)},
                    {"precision_std", OrNull(p.stddev)}, {"positive_mean", OrNull(p.positive_mean)},
                    {"negative_mean", OrNull(p.negative_mean)}, {"ap_at_0.1", OrNull(result.ap[i])},
                    {"per_seed", seeds}});
  }
  const AudioInputOptions& in = options.input;
  const Json doc = {{"noise", "white Gaussian, sigma^2 = channel power / 10^(SNR/10), power over the whole recording"},
                    {"seeds", options.sweep.seeds},
                    {"seed", options.sweep.seed},
                    {"heuristic", {{"positive_fraction", in.heuristic.positive_fraction},
                                   {"negative_fraction", in.heuristic.negative_fraction},
                                   {"window_s", in.volume.window_s},
                                   {"measure", VolumeMeasureName(in.volume.measure)}}},
                    {"points", rows}};
  return JsonText(doc, 1);
}

PlotSpec SnrCurvePlot(const SnrSweepJobResult& result) {
  PlotSpec plot;
  plot.title = "Label heuristic precision and AP@0.1 under white noise";
  plot.x_label = "SNR / dB";
  plot.y_label = "Precision, AP@0.1";
  plot.y_min = 0;
  plot.y_max = 1;
  PlotSeries precision{"Label Heuristic Precision", {}, {}, 220, 0, 0, 5};
  PlotSeries ap_series{"AV-Det AP@0.1", {}, {}, 0, 0, 220, 17};
  double x_min = 1e300, x_max = -1e300;
  for (size_t i = 0; i < result.points.size(); ++i) {
    const SweepPoint& p = result.points[i];
    if (!p.snr_db) {
      if (p.mean) plot.hlines.push_back({*p.mean, "no noise"});
      continue;
    }
    x_min = std::min(x_min, *p.snr_db);
    x_max = std::max(x_max, *p.snr_db);
    if (p.mean) {
      precision.x.push_back(*p.snr_db);
      precision.y.push_back(*p.mean);
    }
    if (result.ap[i]) {
      ap_series.x.push_back(*p.snr_db);
      ap_series.y.push_back(*result.ap[i]);
    }
  }
  plot.x_min = x_min <= x_max ? x_min : 0;
  plot.x_max = x_min < x_max ? x_max : plot.x_min + 1;
  plot.series.push_back(precision);
  if (!ap_series.x.empty()) plot.series.push_back(ap_series);
  return plot;
}

std::string RenderSnrSweepTable(const SnrSweepJobResult& result) {
  std::string out =
      Format("%8s %6s %10s %8s %10s %10s %8s\n", "SNR dB", "seeds", "precision", "spread", "positive", "negative", "AP@0.1");
  for (size_t i = 0; i < result.points.size(); ++i) {
    const SweepPoint& p = result.points[i];
    const std::optional<double>& ap = result.ap[i];
    out += Format("%8s %6zu %10s %8.4f %10s %10s %8s\n",
                  p.snr_db ? std::to_string(static_cast<int>(*p.snr_db)).c_str() : "none", p.per_seed.size(),
                  Percent(p.mean).c_str(), p.stddev.value_or(0), Percent(p.positive_mean).c_str(),
                  Percent(p.negative_mean).c_str(), ap ? std::to_string(*ap).substr(0, 6).c_str() : "-");
  }
  return out;
}

}  // namespace avdet
