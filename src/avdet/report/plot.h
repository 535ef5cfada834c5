// Line plots as PNG and SVG through PLplot (its cairo driver), and the same
// data as pgfplots code a LaTeX paper can include.
#pragma once

#include <string>
#include <vector>

namespace avdet {

struct PlotSeries {
  std::string name;
  std::vector<double> x, y;
  int red = 0, green = 0, blue = 255;
  int marker = 0;  // PLplot symbol code; 0: line only
  bool line = true;
  int style = 1;   // line style: 1 solid, 2..8 PLplot's dashes (pllsty), the same in pgfplots
};

struct PlotHLine {
  double y = 0;
  std::string label;  // written at the right end
};

struct PlotSpec {
  std::string title;
  std::string x_label;
  std::string y_label;
  double x_min = 0, x_max = 1, y_min = 0, y_max = 1;
  std::vector<PlotSeries> series;
  std::vector<PlotHLine> hlines;
  int width = 1000, height = 400;  // pixels of the PNG
  bool legend = true;  // beside the axes, on the right (never over the curves)
};

// Writes `png` and `svg` (either may be empty) atomically.
void WritePlot(const PlotSpec& spec, const std::string& png, const std::string& svg);

// A pgfplots axis with one \addplot per series, in the paper's style.
std::string PgfplotsCode(const PlotSpec& spec);

}  // namespace avdet
