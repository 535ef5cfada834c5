// The paper's tables from a user's predictions (`avdet tables`): an
// experiment manifest in, Table I / Table II out, every cell with a
// bootstrap confidence interval and, on request, the published figure.
//
// The manifest's format is io/manifest_reader.h's.
#pragma once

#include <nlohmann/json.hpp>

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "avdet/core/enum_names.h"
#include "avdet/io/manifest_reader.h"
#include "avdet/io/published_results_reader.h"
#include "avdet/metrics/bootstrap.h"
#include "avdet/metrics/evaluation.h"

namespace avdet {

// A row trained with several seeds (the manifest's "seeds"): each seed's
// figure, their mean, sample standard deviation (n - 1), minimum and maximum.
// Seeds whose figure is undefined (n/a) are left out of the statistics.
struct SeedSpread {
  std::vector<uint64_t> seeds;              // as listed, the row's own first
  std::vector<std::optional<double>> values;  // one per seed
  int n = 0;                                // seeds with a value
  double mean = 0, sd = 0, min = 0, max = 0;
};

struct Cell {
  // With seeds, the mean over them; the interval then is the bootstrap's
  // of that mean (each resample's figure averaged over the seeds).
  std::optional<double> value;
  std::optional<Interval> interval;
  std::optional<double> published;
  // CD cells: the images the figure is a mean over (ground truth and a
  // prediction at CD's score); a CD of fewer than kFewCdImages shows it.
  std::optional<int64_t> images;  // with seeds: the fewest of any seed with a CD
  std::optional<SeedSpread> seeds;
};

// Below this many images a CD cell names its image count, since one or two
// images decide it; an interval of zero width (every resample alike) is
// never printed as if it were one.
inline constexpr int64_t kFewCdImages = 10;

struct PairedComparison {
  std::string a, b, split, metric;
  double a_better = 0;  // share of resamples where a beats b (ties count half)
};

struct PaperTable {
  std::string table;  // teacher | student
  std::vector<std::string> splits, metrics;
  struct Row {
    std::string name, group, published;
    bool provided = false;
    std::map<std::string, Cell> cells;  // "<split>/<metric>"
    std::map<std::string, EvaluationResult> evaluation;  // per split, with curves (with seeds: the first's)
    // The predictions file of every split ("*"), where the row has one (a
    // heatmap row's boxes, a baseline row's output: in the folder the
    // tables job writes); empty otherwise.
    std::string predictions;
  };
  std::vector<Row> rows;
  std::vector<PairedComparison> comparisons;
  BootstrapOptions bootstrap;
  EvaluationOptions evaluation;
};

struct TableOptions {
  BootstrapOptions bootstrap;
  EvaluationOptions evaluation;          // its thresholds are taken from the metrics
  bool compare_published = false;        // look up each row's published figures
  std::string published_results;         // a published-results.json; empty: the compiled-in one
  std::vector<std::pair<std::string, std::string>> pairs;  // rows to compare: (A, B), both named

  // The bootstrap's options, CD's, and non-empty row names in `pairs`.
  bool IsValid(std::string* error) const;
};

PaperTable BuildPaperTable(const Manifest& manifest, const TableOptions& options);

std::string RenderPaperTableMarkdown(const PaperTable& table);
// Where the LaTeX table puts each cell's bootstrap interval: on a line of
// its own below the row's values (the default: Table I with intervals fits
// a two-column IEEEtran `table*`, 516 pt), beside each value (wider: for a
// one-column page in landscape), or nowhere.
enum class IntervalPlacement { kBelow, kBeside, kNone };
inline constexpr EnumName<IntervalPlacement> kIntervalPlacementNames[] = {
    {IntervalPlacement::kBelow, "below"}, {IntervalPlacement::kBeside, "beside"}, {IntervalPlacement::kNone, "none"}};

// A booktabs tabular, at \footnotesize with 3 pt column gaps and the row
// names in a 3.2 cm ragged column (needs \usepackage{booktabs,array}).
std::string RenderPaperTableLatex(const PaperTable& table, IntervalPlacement intervals = IntervalPlacement::kBelow);
std::string RenderPaperTableCsv(const PaperTable& table);
nlohmann::ordered_json PaperTableJson(const PaperTable& table);

}  // namespace avdet
