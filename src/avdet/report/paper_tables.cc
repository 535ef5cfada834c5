#include "avdet/report/paper_tables.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "avdet/core/error.h"
#include "avdet/core/random.h"
#include "avdet/io/coco_reader.h"
#include "avdet/io/ground_truth_reader.h"
#include "avdet/io/json_document.h"
#include "avdet/io/splits_reader.h"
#include "avdet/report/csv.h"
#include "avdet/report/markup.h"
#include "avdet/report/published_results.h"
#include "avdet/report/score_report.h"

namespace avdet {
namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

namespace {

bool LowerIsBetter(const std::string& metric) { return metric == "CD"; }

}  // namespace

bool TableOptions::IsValid(std::string* error) const {
  if (!bootstrap.IsValid(error) || !evaluation.center_distance.IsValid(error)) return false;
  for (const auto& [a, b] : pairs) {
    if (a.empty() || b.empty()) return Invalid(error, "--compare expects two row names A,B");
  }
  return true;
}

PaperTable BuildPaperTable(const Manifest& manifest, const TableOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  PaperTable table;
  table.table = manifest.table;
  table.bootstrap = options.bootstrap;
  const GroundTruthSet gt = ReadGroundTruth(manifest.ground_truth);
  std::vector<Split> splits = manifest.splits_file.empty() ? std::vector<Split>{FullSplit()} : ReadSplits(manifest.splits_file);
  table.splits = manifest.splits;
  if (table.splits.empty()) {
    for (const Split& s : splits) table.splits.push_back(s.name);
  }
  table.metrics = manifest.metrics;
  if (table.metrics.empty()) {
    table.metrics = manifest.table == "student" ? std::vector<std::string>{"AP@0.1", "AP@0.2", "CD"}
                                                : std::vector<std::string>{"AP@0.1", "AP@0.2", "AP@0.3", "CD"};
  }
  EvaluationOptions eval = options.evaluation;
  eval.iou_thresholds.clear();
  for (const std::string& m : table.metrics) {
    if (m == "CD") continue;
    const auto t = ManifestApThreshold(m);
    if (!t) throw InputError(manifest.path, "columns.metrics", "expected CD or AP@<t> with t in (0, 1], found \"" + PrintableText(m) + "\"");
    eval.iou_thresholds.push_back(*t);
  }
  if (eval.iou_thresholds.empty()) eval.iou_thresholds = {0.1};
  if (!eval.IsValid(&error)) throw std::invalid_argument(error);
  table.evaluation = eval;

  // Published figures.
  Json published;
  if (options.compare_published) {
    if (options.published_results.empty()) {
      published = ParsePublishedResults(Json::parse(PublishedResultsJson()), "the built-in published results");
    } else {
      published = ReadPublishedResults(options.published_results);
    }
  }
  auto published_value = [&](const std::string& row, const std::string& split, const std::string& metric) -> std::optional<double> {
    if (published.is_null() || row.empty()) return std::nullopt;
    const Json& rows = published[table.table == "student" ? "table_student" : "table_teacher"]["rows"];
    for (const Json& r : rows) {
      if (r["approach"] != row) continue;
      const Json& cell = table.table == "student" ? r : (r.contains(split) ? r[split] : Json());
      if (cell.is_object() && cell.contains(metric) && cell[metric].is_number()) return cell[metric].get<double>();
    }
    return std::nullopt;
  };

  // The split's images and resamples, shared by every row.
  struct SplitData {
    Split split;
    std::vector<uint32_t> images;
    std::vector<std::vector<uint16_t>> resamples;  // over `images`
  };
  std::vector<SplitData> split_data;
  for (const std::string& name : table.splits) {
    const auto it = std::find_if(splits.begin(), splits.end(), [&](const Split& s) { return s.name == name; });
    if (it == splits.end()) {
      throw InputError(manifest.path, "columns.splits",
                       manifest.splits_file.empty()
                           ? "no split \"" + PrintableText(name) + "\": without a splits file the only split is \"full\""
                           : "the splits file " + manifest.splits_file + " has no split \"" + PrintableText(name) + "\"");
    }
    SplitData d{*it, {}, {}};
    for (size_t i = 0; i < gt.NumImages(); ++i) {
      if (it->Contains(gt.images()[i])) d.images.push_back(static_cast<uint32_t>(i));
    }
    BootstrapOptions b = options.bootstrap;
    b.seed = DeriveSeed(options.bootstrap.seed, split_data.size());
    if (!d.images.empty()) d.resamples = DrawResamples(d.images.size(), b);
    split_data.push_back(std::move(d));
  }

  // samples[row][split/metric] per resample, for the paired comparisons.
  std::vector<std::map<std::string, std::vector<double>>> samples(manifest.rows.size());
  // Each predictions file is read and matched once, whatever the splits.
  struct Measured {
    PredictionSet preds;
    ImageEvaluations images;
    std::vector<uint32_t> pooled;
  };
  std::map<std::string, Measured> measured;
  const auto measure = [&](const std::string& file) -> const Measured& {
    auto it = measured.find(file);
    if (it == measured.end()) {
      Measured m;
      m.preds = ReadCocoResults(file, gt, ResultsReadOptions{true});
      m.images = EvaluateImages(m.preds, gt, eval);
      m.pooled = PooledOrder(m.images.matches, eval.protocol);
      it = measured.emplace(file, std::move(m)).first;
    }
    return it->second;
  };
  for (size_t r = 0; r < manifest.rows.size(); ++r) {
    const ManifestRow& mrow = manifest.rows[r];
    PaperTable::Row row{mrow.name, mrow.group, mrow.published, false, {}, {}, {}};
    if (const auto it = mrow.predictions.find("*"); it != mrow.predictions.end()) row.predictions = it->second;
    // The row's runs: its own predictions, then its other seeds'.
    std::vector<const std::map<std::string, std::string>*> runs = {&mrow.predictions};
    for (const ManifestSeedRun& s : mrow.seeds) runs.push_back(&s.predictions);
    const bool seeded = !mrow.seeds.empty();
    for (const SplitData& d : split_data) {
      const std::string& split = d.split.name;
      for (const std::string& metric : table.metrics) {
        row.cells[split + "/" + metric].published = published_value(mrow.published, split, metric);
      }
      std::vector<const Measured*> run_data;
      for (size_t k = 0; k < runs.size(); ++k) {
        auto file = runs[k]->find(split);
        if (file == runs[k]->end()) file = runs[k]->find("*");
        if (file == runs[k]->end()) {
          if (k == 0) break;
          throw InputError(manifest.path, "rows[" + std::to_string(r) + "].seeds[" + std::to_string(k - 1) + "]",
                           "no predictions for the split \"" + PrintableText(split) + "\", which the row's own have");
        }
        run_data.push_back(&measure(file->second));
      }
      if (run_data.empty()) continue;
      row.provided = true;
      std::vector<EvaluationResult> results;
      for (const Measured* m : run_data) results.push_back(CombineSplits(m->images, gt, {d.split}, eval));
      row.evaluation[split] = results[0];
      // Point values, then the resamples (averaged over the seeds).
      size_t t = 0;
      for (const std::string& metric : table.metrics) {
        Cell& cell = row.cells[split + "/" + metric];
        std::vector<std::optional<double>> values;
        for (const EvaluationResult& result : results) {
          const SplitResult& s = result.splits[0];
          values.push_back(metric == "CD" ? s.center_distance.cd : std::optional<double>(s.ap[t].ap));
          if (metric == "CD" && (s.center_distance.cd || results.size() == 1)) {
            const int64_t n = s.center_distance.images_with_both;
            cell.images = cell.images ? std::min(*cell.images, n) : n;
          }
        }
        if (!seeded) {
          cell.value = values[0];
        } else {
          SeedSpread spread;
          spread.seeds.push_back(*mrow.seed);
          for (const ManifestSeedRun& s : mrow.seeds) spread.seeds.push_back(s.seed);
          spread.values = values;
          double sum = 0;
          for (const auto& v : values) {
            if (!v) continue;
            spread.min = spread.n == 0 ? *v : std::min(spread.min, *v);
            spread.max = spread.n == 0 ? *v : std::max(spread.max, *v);
            sum += *v;
            ++spread.n;
          }
          if (spread.n > 0) {
            spread.mean = sum / spread.n;
            double squares = 0;
            for (const auto& v : values) {
              if (v) squares += (*v - spread.mean) * (*v - spread.mean);
            }
            spread.sd = spread.n > 1 ? std::sqrt(squares / (spread.n - 1)) : 0.0;
            cell.value = spread.mean;
          }
          cell.seeds = std::move(spread);
        }
        std::vector<double>& samples_of = samples[r][split + "/" + metric];
        std::vector<uint16_t> weight_of(gt.NumImages(), 0);
        for (const auto& resample : d.resamples) {
          for (size_t k = 0; k < d.images.size(); ++k) weight_of[d.images[k]] = resample[k];
          double sum = 0;
          int n = 0;
          for (const Measured* m : run_data) {
            const std::optional<double> v =
                metric == "CD" ? WeightedCenterDistance(m->images.center_distance, weight_of)
                               : WeightedAveragePrecision(m->images.matches, m->pooled, weight_of, t, eval.protocol);
            if (v) {
              sum += *v;
              ++n;
            }
          }
          samples_of.push_back(n > 0 ? sum / n : std::nan(""));
        }
        cell.interval = PercentileInterval(samples_of, options.bootstrap.confidence);
        if (metric != "CD") ++t;
      }
    }
    table.rows.push_back(std::move(row));
  }
  // Paired comparisons on the shared resamples.
  for (const auto& [a, b] : options.pairs) {
    auto index = [&](const std::string& name) {
      for (size_t r = 0; r < manifest.rows.size(); ++r) {
        if (manifest.rows[r].name == name) return r;
      }
      throw std::invalid_argument("no row named " + name + " to compare");
    };
    const size_t ia = index(a), ib = index(b);
    for (const std::string& split : table.splits) {
      for (const std::string& metric : table.metrics) {
        const std::string key = split + "/" + metric;
        const auto& va = samples[ia][key];
        const auto& vb = samples[ib][key];
        if (va.empty() || va.size() != vb.size()) continue;
        double wins = 0, n = 0;
        for (size_t k = 0; k < va.size(); ++k) {
          if (!std::isfinite(va[k]) || !std::isfinite(vb[k])) continue;
          n += 1;
          if (va[k] == vb[k]) wins += 0.5;
          else if (LowerIsBetter(metric) ? va[k] < vb[k] : va[k] > vb[k]) wins += 1;
        }
        if (n > 0) table.comparisons.push_back({a, b, split, metric, wins / n});
      }
    }
  }
  return table;
}

namespace {

std::string MetricText(double v, const std::string& metric) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), metric == "CD" ? "%.2f" : "%.4f", v);
  return buf;
}

// The best value per column, overall and among self-supervised rows.
struct Best {
  std::map<std::string, double> all, self_supervised;
};
Best FindBest(const PaperTable& t) {
  Best best;
  for (const auto& row : t.rows) {
    for (const auto& entry : row.cells) {
      const std::string& key = entry.first;
      const double* value = entry.second.value ? &*entry.second.value : nullptr;
      if (!value) continue;
      const bool lower = LowerIsBetter(key.substr(key.find('/') + 1));
      auto update = [&](std::map<std::string, double>& m) {
        const auto it = m.find(key);
        if (it == m.end() || (lower ? *value < it->second : *value > it->second)) m[key] = *value;
      };
      update(best.all);
      if (row.group == "self-supervised") update(best.self_supervised);
    }
  }
  return best;
}

}  // namespace

namespace {

// An interval worth printing: one of some width.
bool HasSpread(const Cell& c) { return c.interval && c.interval->low < c.interval->high; }
bool FewImages(const Cell& c) { return c.images && *c.images < kFewCdImages; }
std::string ImageCount(const Cell& c) { return std::to_string(*c.images) + (*c.images == 1 ? " image" : " images"); }
bool Seeded(const PaperTable& t) {
  for (const auto& row : t.rows) {
    for (const auto& [key, cell] : row.cells) {
      if (cell.seeds) return true;
    }
  }
  return false;
}
// "±0.0520 (0.3205 to 0.4660, 5 seeds)"; a seed without a value is counted apart.
// Below two seeds with a value, only the count.
std::string SeedText(const SeedSpread& s, const std::string& m, const char* plus_minus, const char* to) {
  std::string text;
  if (s.n > 1) text = std::string(plus_minus) + MetricText(s.sd, m) + " (" + MetricText(s.min, m) + to + MetricText(s.max, m) + ", ";
  else text = "(";  // one seed has no spread
  text += std::to_string(s.n) + (s.n == 1 ? " seed" : " seeds");
  if (s.n < static_cast<int>(s.values.size())) text += ", " + std::to_string(s.values.size() - s.n) + " n/a";
  return text + ")";
}

}  // namespace

std::string RenderPaperTableMarkdown(const PaperTable& t) {
  const Best best = FindBest(t);
  std::ostringstream out;
  out << "| Approach |";
  for (const auto& s : t.splits) {
    for (const auto& m : t.metrics) out << " " << MarkdownCell(s) << " " << MarkdownCell(m) << (LowerIsBetter(m) ? " ↓" : " ↑") << " |";
  }
  out << "\n|---|";
  for (size_t k = 0; k < t.splits.size() * t.metrics.size(); ++k) out << "---|";
  out << "\n";
  for (const auto& row : t.rows) {
    out << "| " << MarkdownCell(row.name) << " |";
    for (const auto& s : t.splits) {
      for (const auto& m : t.metrics) {
        const Cell& c = row.cells.at(s + "/" + m);
        std::string text = !row.provided ? "not provided" : c.value ? MetricText(*c.value, m) : "n/a";
        if (c.value && best.all.count(s + "/" + m) && *c.value == best.all.at(s + "/" + m)) text = "**" + text + "**";
        else if (c.value && row.group == "self-supervised" && *c.value == best.self_supervised.at(s + "/" + m)) text = "*" + text + "*";
        if (row.provided && c.seeds) text += " " + SeedText(*c.seeds, m, "±", " to ");
        if (c.value && HasSpread(c)) {
          text += " [" + MetricText(c.interval->low, m) + ", " + MetricText(c.interval->high, m) + "]";
        } else if (c.value && c.interval) {
          text += " [no spread]";
        }
        if (c.value && FewImages(c)) text += " (" + ImageCount(c) + ")";
        if (c.published) {
          text += " (paper " + MetricText(*c.published, m);
          if (c.value) text += ", Δ " + std::string(*c.value >= *c.published ? "+" : "") + MetricText(*c.value - *c.published, m);
          text += ")";
        }
        out << " " << text << " |";
      }
    }
    out << "\n";
  }
  out << "\n" << static_cast<int>(std::lround(t.bootstrap.confidence * 100)) << "% bootstrap intervals over images, "
      << t.bootstrap.resamples << " resamples per split (seed " << t.bootstrap.seed << "); protocol "
      << ProtocolName(t.evaluation.protocol) << "; CD over predictions with score >= "
      << FormatThreshold(t.evaluation.center_distance.min_score) << ". Bold: best; italics: best self-supervised.\n";
  if (Seeded(t)) {
    out << "Rows trained with several seeds: the mean over the seeds ± their standard deviation (n - 1), their "
           "minimum to maximum, and the bootstrap interval of the seeds' mean.\n";
  }
  if (!t.comparisons.empty()) {
    out << "\n| A | B | split | metric | P(A better than B) |\n|---|---|---|---|---|\n";
    for (const auto& c : t.comparisons) {
      out << "| " << MarkdownCell(c.a) << " | " << MarkdownCell(c.b) << " | " << MarkdownCell(c.split) << " | "
          << MarkdownCell(c.metric) << " | " << MetricText(c.a_better, "AP") << " |\n";
    }
  }
  return out.str();
}

std::string RenderPaperTableLatex(const PaperTable& t, IntervalPlacement intervals) {
  const Best best = FindBest(t);
  const auto escape = [](const std::string& s) { return LatexText(s); };
  // Intervals on a line of their own are shorter: AP with two decimals,
  // CD with three significant digits.
  auto bound = [&](double v, const std::string& m) {
    if (intervals == IntervalPlacement::kBeside) return MetricText(v, m);
    char buf[32];
    std::snprintf(buf, sizeof(buf), m == "CD" ? "%.3g" : "%.2f", v);
    return std::string(buf);
  };
  const size_t columns = t.splits.size() * t.metrics.size();
  std::ostringstream out;
  out << "% Requires \\usepackage{booktabs,array}. Intervals: " << NameOf(kIntervalPlacementNames, intervals)
      << (intervals == IntervalPlacement::kBelow ? " (sized for a two-column table*, 516 pt)" : "") << ".\n"
      << "{\\footnotesize\\setlength{\\tabcolsep}{3pt}%\n"
      << "\\begin{tabular}{@{}>{\\raggedright\\arraybackslash}p{3.2cm}";
  for (size_t k = 0; k < columns; ++k) out << "c";
  out << "@{}}\n\\toprule\n";
  out << "Approach";
  for (const auto& s : t.splits) out << " & \\multicolumn{" << t.metrics.size() << "}{c}{" << escape(s) << "}";
  out << " \\\\\n";
  for (const auto& s : t.splits) {
    (void)s;
    for (const auto& m : t.metrics) out << " & " << escape(m) << (LowerIsBetter(m) ? " $\\downarrow$" : " $\\uparrow$");
  }
  out << " \\\\\n\\midrule\n";
  std::string group;
  for (const auto& row : t.rows) {
    if (!group.empty() && row.group != group) out << "\\midrule\n";
    group = row.group;
    out << escape(row.name);
    for (const auto& s : t.splits) {
      for (const auto& m : t.metrics) {
        const Cell& c = row.cells.at(s + "/" + m);
        // (appended piecewise: GCC 12 warns falsely on `"$" + temporary + "$"`)
        const auto math = [](const char* open, const std::string& body, const char* close) {
          std::string text(open);
          text.append(body).append(close);
          return text;
        };
        std::string v = !row.provided ? "--" : c.value ? math("$", MetricText(*c.value, m), "$") : "n/a";
        if (c.value && *c.value == best.all.at(s + "/" + m)) v = math("$\\mathbf{", MetricText(*c.value, m), "}$");
        else if (c.value && row.group == "self-supervised" && *c.value == best.self_supervised.at(s + "/" + m)) v = math("$\\mathit{", MetricText(*c.value, m), "}$");
        if (row.provided && c.seeds && c.seeds->n > 1) v += math("${\\scriptstyle\\pm ", bound(c.seeds->sd, m), "}$");
        std::string interval =
            HasSpread(c) ? "{\\scriptsize[" + bound(c.interval->low, m) + ", " + bound(c.interval->high, m) + "]}" : "";
        if (row.provided && c.seeds && c.seeds->n > 1) {
          interval += "{\\scriptsize(" + bound(c.seeds->min, m) + "--" + bound(c.seeds->max, m) + ", " +
                      std::to_string(c.seeds->n) + (c.seeds->n == 1 ? " seed" : " seeds") + ")}";
        }
        if (c.value && FewImages(c)) interval += "{\\scriptsize(" + ImageCount(c) + ")}";
        if (intervals == IntervalPlacement::kBeside && !interval.empty()) v += "\\," + interval;
        // Below: the value and its interval stacked in the cell, top-aligned
        // with the row's name (which may wrap).
        if (intervals == IntervalPlacement::kBelow && !interval.empty()) {
          v = "\\begin{tabular}[t]{@{}c@{}}" + v + "\\\\" + interval + "\\end{tabular}";
        }
        out << " & " << v;
      }
    }
    out << " \\\\" << (intervals == IntervalPlacement::kBelow && row.provided ? "[2pt]" : "") << "\n";
  }
  out << "\\bottomrule\n\\end{tabular}}\n";
  return WithLatexUnicodeDefault(out.str());
}

std::string RenderPaperTableCsv(const PaperTable& t) {
  std::ostringstream out;
  const bool seeded = Seeded(t);
  out << "approach,group,split,metric,value,ci_low,ci_high,published" << (seeded ? ",seeds,seed_sd,seed_min,seed_max" : "") << "\n";
  for (const auto& row : t.rows) {
    for (const auto& s : t.splits) {
      for (const auto& m : t.metrics) {
        const Cell& c = row.cells.at(s + "/" + m);
        out << CsvQuoted(row.name) << "," << CsvField(row.group) << "," << CsvField(s) << "," << CsvField(m) << ","
            << (c.value ? MetricText(*c.value, "AP@") : "") << "," << (c.interval ? MetricText(c.interval->low, "AP@") : "") << ","
            << (c.interval ? MetricText(c.interval->high, "AP@") : "") << "," << (c.published ? MetricText(*c.published, "AP@") : "");
        if (seeded) {
          const bool any = c.seeds && c.seeds->n > 0;
          out << "," << (c.seeds ? std::to_string(c.seeds->n) : "") << "," << (any ? MetricText(c.seeds->sd, "AP@") : "") << ","
              << (any ? MetricText(c.seeds->min, "AP@") : "") << "," << (any ? MetricText(c.seeds->max, "AP@") : "");
        }
        out << "\n";
      }
    }
  }
  return out.str();
}

Json PaperTableJson(const PaperTable& t) {
  auto opt = [](const std::optional<double>& v) { return v ? Json(*v) : Json(nullptr); };
  Json j;
  j["table"] = t.table;
  j["protocol"] = ProtocolName(t.evaluation.protocol);
  j["bootstrap"] = {{"resamples", t.bootstrap.resamples}, {"seed", t.bootstrap.seed}, {"confidence", t.bootstrap.confidence}};
  j["columns"] = {{"splits", t.splits}, {"metrics", t.metrics}};
  Json rows = Json::array();
  for (const auto& row : t.rows) {
    Json r = {{"name", row.name}, {"group", row.group}, {"published_row", row.published}, {"provided", row.provided}};
    Json cells = Json::object();
    for (const auto& s : t.splits) {
      Json split = Json::object();
      for (const auto& m : t.metrics) {
        const Cell& c = row.cells.at(s + "/" + m);
        split[m] = {{"value", opt(c.value)},
                    {"ci", c.interval ? Json::array({c.interval->low, c.interval->high}) : Json(nullptr)},
                    {"published", opt(c.published)}};
        if (c.images) split[m]["images"] = *c.images;
        if (c.seeds) {
          Json values = Json::array();
          for (const auto& v : c.seeds->values) values.push_back(opt(v));
          const bool any = c.seeds->n > 0;
          split[m]["seeds"] = {{"seeds", c.seeds->seeds}, {"values", values}, {"n", c.seeds->n},
                               {"mean", any ? Json(c.seeds->mean) : Json(nullptr)},
                               {"sd", any ? Json(c.seeds->sd) : Json(nullptr)},
                               {"min", any ? Json(c.seeds->min) : Json(nullptr)},
                               {"max", any ? Json(c.seeds->max) : Json(nullptr)}};
        }
      }
      cells[s] = split;
    }
    r["splits"] = cells;
    rows.push_back(r);
  }
  j["rows"] = rows;
  Json comparisons = Json::array();
  for (const auto& c : t.comparisons) {
    comparisons.push_back({{"a", c.a}, {"b", c.b}, {"split", c.split}, {"metric", c.metric}, {"p_a_better", c.a_better}});
  }
  j["comparisons"] = comparisons;
  return j;
}

}  // namespace avdet
