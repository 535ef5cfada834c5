// The paper's tables from a user's predictions (`avdet tables`): an
// experiment manifest in, Table I / Table II out, every cell with a
// bootstrap confidence interval and, on request, the published figure.
//
// Manifest (JSON; paths relative to the manifest's directory):
//   {"ground_truth": "test/",            VOC directory or COCO JSON
//    "splits": "splits.json",            optional; default: one split "full"
//    "table": "teacher" | "student",     which published table to compare with
//    "columns": {"splits": ["full", "dynamic"], "metrics": ["AP@0.1", ..., "CD"]},  optional
//    "rows": [{"name": "AV-Det 6-channel", "group": "self-supervised",
//              "published": "AV-Det 6-channel",               optional
//              "predictions": "pred.json"                     one file for every split,
//                         | {"full": "a.json", "dynamic": "b.json"},  or one per split
//              "heatmaps": "heatmaps/"}]}                     or AV-Det heatmaps
// Groups: baseline, oracle, self-supervised, student. A row without
// predictions is listed as "not provided".
#pragma once

#include <nlohmann/json.hpp>

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "avdet/metrics/bootstrap.h"
#include "avdet/metrics/evaluation.h"

namespace avdet {

struct ManifestRow {
  std::string name;
  std::string group = "self-supervised";
  std::string published;                           // row name in the published table
  std::map<std::string, std::string> predictions;  // split -> file; "*": every split
  std::string heatmaps;                            // a directory, converted by the caller
};

struct Manifest {
  std::string path;
  std::string ground_truth;
  std::string splits_file;
  std::string table = "teacher";
  std::vector<std::string> splits;   // columns; default: every split of the splits file
  std::vector<std::string> metrics;  // default: AP@0.1, AP@0.2, AP@0.3, CD (teacher) / AP@0.1, AP@0.2, CD
  std::vector<ManifestRow> rows;
};

// Throws InputError naming the file and JSON path.
Manifest ReadManifest(const std::string& path);

// A published-results.json (results/paper/ holds the paper's): an object
// whose "table_teacher" and "table_student" (each optional) hold "rows", an
// array of objects with a string "approach" and numeric figures (per split
// for the teacher table). Throws InputError naming the file and JSON path.
nlohmann::ordered_json ReadPublishedResults(const std::string& path);
nlohmann::ordered_json ParsePublishedResults(const nlohmann::ordered_json& doc, const std::string& path);

struct Cell {
  std::optional<double> value;
  std::optional<Interval> interval;
  std::optional<double> published;
};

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
    std::map<std::string, EvaluationResult> evaluation;  // per split, with curves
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
std::string RenderPaperTableLatex(const PaperTable& table);
std::string RenderPaperTableCsv(const PaperTable& table);
nlohmann::ordered_json PaperTableJson(const PaperTable& table);

}  // namespace avdet
