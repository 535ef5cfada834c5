#include "avdet/report/plot.h"
#include "avdet/core/output_error.h"

#include <plplot/plplot.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <mutex>
#include <sstream>
#include <stdexcept>

namespace avdet {
namespace {

std::mutex plplot_mutex;  // PLplot keeps global state

void Draw(const PlotSpec& spec, const char* device, const std::string& path) {
  const std::string temp = path + ".tmp." + std::to_string(::getpid());
  {
    std::lock_guard<std::mutex> lock(plplot_mutex);
    PLINT stream;
    plmkstrm(&stream);
    plsdev(device);
    plsfnam(temp.c_str());
    plspage(0, 0, spec.width, spec.height, 0, 0);
    plscolbg(255, 255, 255);
    plscol0(1, 0, 0, 0);
    plinit();
    plcol0(1);
    plschr(0, 0.9);
    plenv(spec.x_min, spec.x_max, spec.y_min, spec.y_max, 0, 2);  // axes with a grid
    pllab(spec.x_label.c_str(), spec.y_label.c_str(), spec.title.c_str());
    int index = 2;
    for (const PlotSeries& s : spec.series) {
      plscol0(index, s.red, s.green, s.blue);
      plcol0(index);
      plwidth(2.0);
      const PLINT n = static_cast<PLINT>(s.x.size());
      if (s.line && n > 1) plline(n, s.x.data(), s.y.data());
      if (s.marker && n > 0) plpoin(n, s.x.data(), s.y.data(), s.marker);
      ++index;
    }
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
    if (spec.legend && !spec.series.empty()) {
      // One line of text per series in its colour, bottom left inside the axes.
      double y = spec.y_min + (0.06 + 0.08 * static_cast<double>(spec.series.size() - 1)) * (spec.y_max - spec.y_min);
      int i = 2;
      for (const PlotSeries& s : spec.series) {
        plcol0(i++);
        plptex(spec.x_min + 0.02 * (spec.x_max - spec.x_min), y, 1, 0, 0.0, s.name.c_str());
        y -= 0.08 * (spec.y_max - spec.y_min);
      }
    }
    plend1();
  }
  std::error_code ec;
  std::filesystem::rename(temp, path, ec);
  if (ec) {
    std::remove(temp.c_str());
    throw OutputError(path, "cannot write the plot: " + ec.message());
  }
}

}  // namespace

void WritePlot(const PlotSpec& spec, const std::string& png, const std::string& svg) {
  if (!png.empty()) Draw(spec, "pngcairo", png);
  if (!svg.empty()) Draw(spec, "svgcairo", svg);
}

std::string PgfplotsCode(const PlotSpec& spec) {
  std::ostringstream out;
  out << "% " << spec.title << "\n";
  out << "\\begin{tikzpicture}\n\\begin{axis}[\n"
      << "  xmin=" << spec.x_min << ", xmax=" << spec.x_max << ",\n"
      << "  ymin=" << spec.y_min << ", ymax=" << spec.y_max << ",\n"
      << "  xlabel={" << spec.x_label << "},\n  ylabel={" << spec.y_label << "},\n"
      << "  xmajorgrids=true, ymajorgrids=true,\n  height=4cm, width=8cm,\n"
      << "  legend style={at={(1.0,0.34)},anchor=north east,nodes=right},\n]\n";
  const char* colors[] = {"red", "blue", "black", "teal", "orange"};
  int i = 0;
  for (const PlotSeries& s : spec.series) {
    out << "\\addplot[" << (s.marker ? "mark=x," : "mark=none,") << colors[i++ % 5] << "]\n  coordinates{\n";
    for (size_t k = 0; k < s.x.size(); ++k) out << "    (" << s.x[k] << "," << s.y[k] << ")\n";
    out << "};\n\\addlegendentry{" << s.name << "}\n";
  }
  for (const PlotHLine& h : spec.hlines) {
    out << "\\draw[thick] (axis cs:" << spec.x_min << "," << h.y << ") -- (axis cs:" << spec.x_max << ","
        << h.y << ");\n";
  }
  out << "\\end{axis}\n\\end{tikzpicture}\n";
  return out.str();
}

}  // namespace avdet
