// The report job (`avdet report`): one self-contained HTML page of a score
// run (report/html_report.h) with the error breakdown and, where the
// images are given, the images of a split that lose the most AP drawn as
// the qualitative figure draws them (pipelines/draw.h): a thumbnail and its
// full-size picture each.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "avdet/pipelines/score.h"

namespace avdet {

// The most images a page shows.
inline constexpr int kMaxReportImages = 48;

struct ReportPageOptions {
  // What is scored, as `avdet score` (the breakdown is always on; curves kept).
  ScoreOptions score;
  // The folder the image keys name files in (as `avdet draw --images`);
  // empty: the page has no pictures.
  std::string images_dir;
  std::string heatmaps_dir;  // heatmaps blended over the pictures; empty: none
  int worst = 6;             // pictures: the images that lose the most AP, 0..kMaxReportImages
  std::string worst_split;   // of this split; empty: the first split
  int thumbnail_width = 440; // pixels, 64..4096
  int full_width = 1280;     // pixels, 64..4096
  std::string title = "avdet report";
  std::string out;           // the .html file, written atomically
  std::vector<std::pair<std::string, std::string>> links;  // (text, href) listed under the title

  bool IsValid(std::string* error) const;
};

struct ReportPageResult {
  std::string path;     // the page written
  ScoreResult run;
  size_t images = 0;    // pictures on the page
};

// Throws InputError for bad input and std::invalid_argument for invalid
// options, before anything is written; never writes over an input.
ReportPageResult RunReportPage(const ReportPageOptions& options);

}  // namespace avdet
