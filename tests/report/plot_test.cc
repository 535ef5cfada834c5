// Plots as PNG, SVG (PLplot) and pgfplots code (report/plot.h).
#include "avdet/report/plot.h"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include "test_util.h"

namespace avdet {
namespace {

TEST(Plot, WritesPngSvgAndPgfplots) {
  testing::ScratchDir dir;
  PlotSpec spec;
  spec.title = "t";
  spec.x_max = 80;
  spec.series.push_back(PlotSeries{"precision", {0, 40, 80}, {0.649, 0.733, 0.86}, 255, 0, 0, 5});
  spec.hlines.push_back({0.5, "half"});
  const std::string png = (dir.path() / "p.png").string(), svg = (dir.path() / "p.svg").string();
  WritePlot(spec, png, svg);
  std::ifstream in(png, std::ios::binary);
  char magic[4] = {};
  in.read(magic, 4);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  std::ifstream s(svg);
  const std::string text((std::istreambuf_iterator<char>(s)), {});
  EXPECT_NE(text.find("<svg"), std::string::npos);
  const std::string tex = PgfplotsCode(spec);
  EXPECT_NE(tex.find("(40,0.733)"), std::string::npos);
  EXPECT_NE(tex.find("\\begin{axis}"), std::string::npos);
}

}  // namespace
}  // namespace avdet
