#include "avdet/report/plot.h"
#include "avdet/core/output_error.h"
#include "avdet/io/atomic_file.h"
#include "avdet/io/output_files.h"
#include "avdet/report/markup.h"

#include <plplot/plplot.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <vector>

namespace avdet {
namespace {

std::mutex plplot_mutex;  // PLplot keeps global state

// PLplot ends the process on an error (plexit) and only warns on others
// (plabort): both become an exception naming the plot instead.
struct PlplotFailure {
  std::string message;
};

int ThrowOnPlplotExit(const char* message) { throw PlplotFailure{message ? message : "PLplot error"}; }

std::string plplot_abort_message;  // under plplot_mutex
void KeepPlplotAbort(const char* message) {
  if (plplot_abort_message.empty()) plplot_abort_message = message ? message : "PLplot error";
}

// The plot drawn with `device` into memory: PLplot never sees a file name
// (it reads "%n" in one as a family member's number, and ends the process
// when it cannot open one); the bytes are written by WriteFileAtomically.
void Draw(const PlotSpec& spec, const char* device, const std::string& path) {
  char* buffer = nullptr;
  size_t size = 0;
  bool closed = false;  // plend1 closed the memory stream: its buffer is ours
  try {
    std::lock_guard<std::mutex> lock(plplot_mutex);
    plsexit(&ThrowOnPlplotExit);
    plsabort(&KeepPlplotAbort);
    plplot_abort_message.clear();
    FILE* memory = open_memstream(&buffer, &size);
    if (!memory) throw OutputError(path, "cannot draw the plot: out of memory");
    PLINT stream;
    plmkstrm(&stream);
    plsdev(device);
    plsfile(memory);  // closed by plend1
    plspage(0, 0, spec.width, spec.height, 0, 0);
    plscolbg(255, 255, 255);
    plscol0(1, 0, 0, 0);
    plinit();
    plcol0(1);
    plschr(0, 0.9);
    // The axes on the left; the legend beside them on the right, outside
    // the curves, its width from the longest name.
    size_t longest = 0;
    for (const PlotSeries& s : spec.series) longest = std::max(longest, s.name.size());
    const bool legend = spec.legend && !spec.series.empty();
    const double legend_share =
        legend ? std::min(0.45, 0.06 + 0.0095 * static_cast<double>(longest) * 1000.0 / spec.width) : 0.0;
    pladv(0);
    plvpor(0.08, 0.97 - legend_share, 0.14, 0.9);
    plwind(spec.x_min, spec.x_max, spec.y_min, spec.y_max);
    plbox("bcnstg", 0, 0, "bcnstvg", 0, 0);  // axes with a grid
    pllab(spec.x_label.c_str(), spec.y_label.c_str(), spec.title.c_str());
    int index = 2;
    for (const PlotSeries& s : spec.series) {
      plscol0(index, s.red, s.green, s.blue);
      plcol0(index);
      plwidth(2.0);
      pllsty(s.style);
      const PLINT n = static_cast<PLINT>(s.x.size());
      if (s.line && n > 1) plline(n, s.x.data(), s.y.data());
      if (s.marker && n > 0) plpoin(n, s.x.data(), s.y.data(), s.marker);
      ++index;
    }
    pllsty(1);
    plcol0(1);
    plwidth(1.5);
    for (const PlotHLine& h : spec.hlines) {
      const PLFLT xs[2] = {spec.x_min, spec.x_max}, ys[2] = {h.y, h.y};
      plline(2, xs, ys);
      if (!h.label.empty()) {
        plptex(spec.x_max - 0.01 * (spec.x_max - spec.x_min), h.y + 0.02 * (spec.y_max - spec.y_min), 1, 0, 1.0,
               h.label.c_str());
      }
    }
    if (legend) {
      const PLINT n = static_cast<PLINT>(spec.series.size());
      std::vector<PLINT> opts(n), colours(n), styles(n), numbers(n, 1);
      std::vector<PLFLT> widths(n, 2.0), scales(n, 1.0);
      std::vector<std::string> symbols(n);
      std::vector<const char*> texts(n), symbol_ptrs(n);
      for (PLINT i = 0; i < n; ++i) {
        const PlotSeries& s = spec.series[static_cast<size_t>(i)];
        opts[i] = (s.line ? PL_LEGEND_LINE : 0) | (s.marker ? PL_LEGEND_SYMBOL : 0);
        colours[i] = i + 2;
        styles[i] = s.style;
        texts[i] = s.name.c_str();
        // The marker's glyph (plpoin's codes: 2 +, 4 o, 5 x; others a dot).
        symbols[i] = s.marker == 2 ? "+" : s.marker == 4 ? "○" : s.marker == 5 ? "×" : "•";
        symbol_ptrs[i] = symbols[i].c_str();
      }
      PLFLT width = 0, height = 0;
      pllegend(&width, &height, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX,
               PL_POSITION_RIGHT | PL_POSITION_OUTSIDE | PL_POSITION_VIEWPORT, 0.015, 0.0, 0.05, 0, 1, 1, 0, 0, n,
               opts.data(), 0.6, 0.75, 1.6, 0.0, colours.data(), texts.data(), nullptr, nullptr, nullptr, nullptr,
               colours.data(), styles.data(), widths.data(), colours.data(), scales.data(), numbers.data(),
               symbol_ptrs.data());
    }
    plend1();
    closed = true;
    if (!plplot_abort_message.empty()) throw PlplotFailure{plplot_abort_message};
  } catch (const PlplotFailure& failure) {
    if (closed) std::free(buffer);  // else PLplot may still hold the stream: left as it is
    throw OutputError(path, "cannot draw the plot: PLplot: " + failure.message);
  }
  const std::string bytes(buffer ? buffer : "", buffer ? size : 0);
  std::free(buffer);
  if (bytes.empty()) throw OutputError(path, "cannot draw the plot: PLplot wrote nothing");
  WriteFileAtomically(path, bytes);
}

}  // namespace

void WritePlot(const PlotSpec& spec, const std::string& png, const std::string& svg) {
  if (!png.empty()) Draw(spec, "pngcairo", png);
  if (!svg.empty()) Draw(spec, "svgcairo", svg);
}

std::string PgfplotsCode(const PlotSpec& spec) {
  std::ostringstream out;
  out << "% " << LatexComment(spec.title) << "\n";
  out << "\\begin{tikzpicture}\n\\begin{axis}[\n"
      << "  xmin=" << spec.x_min << ", xmax=" << spec.x_max << ",\n"
      << "  ymin=" << spec.y_min << ", ymax=" << spec.y_max << ",\n"
      << "  xlabel={" << LatexText(spec.x_label) << "},\n  ylabel={" << LatexText(spec.y_label) << "},\n"
      << "  xmajorgrids=true, ymajorgrids=true,\n  height=4cm, width=8cm,\n"
      // The legend beside the axes, never over the curves or the labels.
      << "  legend style={at={(1.03,1)},anchor=north west,font=\\footnotesize,cells={anchor=west}},\n]\n";
  for (const PlotSeries& s : spec.series) {
    // Each series in its own colour (and line style), as in the PNG.
    const char* dashes[] = {"solid", "solid", "dashed", "dotted", "dashdotted", "densely dashed", "loosely dotted",
                            "densely dotted", "loosely dashed"};
    const char* mark = !s.marker ? "mark=none," : s.marker == 5 ? "mark=x," : s.marker == 2 ? "mark=+," : s.marker == 4 ? "mark=o," : "mark=*,";
    out << "\\addplot[" << mark << "color={rgb,255:red," << s.red << ";green,"
        << s.green << ";blue," << s.blue << "}," << dashes[std::clamp(s.style, 1, 8)] << "]\n  coordinates{\n";
    for (size_t k = 0; k < s.x.size(); ++k) out << "    (" << s.x[k] << "," << s.y[k] << ")\n";
    out << "};\n\\addlegendentry{" << LatexText(s.name) << "}\n";
  }
  for (const PlotHLine& h : spec.hlines) {
    out << "\\draw[thick] (axis cs:" << spec.x_min << "," << h.y << ") -- (axis cs:" << spec.x_max << ","
        << h.y << ");\n";
  }
  out << "\\end{axis}\n\\end{tikzpicture}\n";
  return WithLatexUnicodeDefault(out.str());
}

}  // namespace avdet
