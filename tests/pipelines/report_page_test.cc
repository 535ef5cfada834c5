// The report page (pipelines/report_page.h, report/html_report.h) on the
// shared synthetic dataset: self-contained, its texts escaped, and loaded in
// a real browser (headless Chromium) with no console error, every image
// decoded and a screenshot that is not blank. The browser checks skip, with
// a message, only where Chromium is not installed.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "avdet/io/ground_truth_reader.h"
#include "avdet/pipelines/report_page.h"
#include "avdet/report/html_report.h"
#include "test_util.h"

namespace avdet {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

TEST(HtmlReport, Base64IsRfc4648sAndTextIsEscaped) {
  // RFC 4648, section 10.
  const std::array<std::pair<const char*, const char*>, 7> vectors = {{{"", ""},
                                                                       {"f", "Zg=="},
                                                                       {"fo", "Zm8="},
                                                                       {"foo", "Zm9v"},
                                                                       {"foob", "Zm9vYg=="},
                                                                       {"fooba", "Zm9vYmE="},
                                                                       {"foobar", "Zm9vYmFy"}}};
  for (const auto& [in, out] : vectors) EXPECT_EQ(Base64(in), out) << in;
  EXPECT_EQ(Base64(std::string("\xff\x00\x80", 3)), "/wCA");
  EXPECT_EQ(HtmlEscape("<a href=\"x\">&'</a>"), "&lt;a href=&quot;x&quot;&gt;&amp;&#39;&lt;/a&gt;");
}

// A predictions file for the shared dataset's test images: each box of the
// first images found, shifted by a third of its width, and one box in the
// sky per image (a background error).
std::string Predictions(const testing::ScratchDir& dir, const GroundTruthSet& gt) {
  nlohmann::json results = nlohmann::json::array();
  for (size_t i = 0; i < gt.NumImages(); ++i) {
    for (const Detection& d : gt.BoxesOf(i)) {
      results.push_back({{"image_id", *gt.images()[i].id}, {"category_id", 1},
                         {"bbox", {d.box.x + d.box.w / 3, d.box.y, d.box.w, d.box.h}}, {"score", 0.5 + 0.4 * (i % 5) / 4.0}});
    }
    if (i % 3 == 0) {
      results.push_back({{"image_id", *gt.images()[i].id}, {"category_id", 1}, {"bbox", {10, 10, 50, 30}}, {"score", 0.8}});
    }
  }
  return dir.Write("pred.json", results.dump());
}

std::string Shell(const std::string& command, const std::string* err = nullptr) {
  const std::string full = command + (err ? " 2>" + *err : " 2>/dev/null");
  FILE* pipe = popen(full.c_str(), "r");
  if (!pipe) return "";
  std::string out;
  std::array<char, 65536> buffer;
  while (const size_t n = fread(buffer.data(), 1, buffer.size(), pipe)) out.append(buffer.data(), n);
  pclose(pipe);
  return out;
}

std::string Chromium() {
  for (const char* name : {"chromium", "chromium-browser", "google-chrome"}) {
    if (!Shell(std::string("command -v ") + name).empty()) return name;
  }
  return "";
}

TEST(ReportPage, OpensInABrowserWithEveryImageDecodedAndNothingFromTheNetwork) {
  testing::ScratchDir dir;
  const std::string dataset = testing::SharedSyntheticDataset();
  const GroundTruthSet gt = ReadGroundTruth(dataset + "/test/coco_gt.json");
  ReportPageOptions o;
  o.score.gt_path = dataset + "/test/coco_gt.json";
  o.score.pred_path = Predictions(dir, gt);
  o.score.splits_path = dir.Write("splits.json", R"({"splits": {"full": ["*"], "<b>odd</b> & co": ["street0*"]}})");
  if (fs::exists(dataset + "/test/static_vehicles.json")) o.score.static_path = dataset + "/test/static_vehicles.json";
  o.images_dir = dataset + "/test";
  o.worst = 3;
  o.thumbnail_width = 320;
  o.full_width = 640;
  o.out = (dir.path() / "report.html").string();
  const ReportPageResult result = RunReportPage(o);
  EXPECT_EQ(result.images, 3u);
  const std::string page = testing::ReadFileBytes(o.out);
  // Self-contained: nothing fetched (the only URL is SVG's namespace name).
  EXPECT_THAT(page, Not(HasSubstr("src=\"http")));
  EXPECT_THAT(page, Not(HasSubstr("href=\"http")));
  EXPECT_THAT(page, Not(HasSubstr("<link")));
  EXPECT_THAT(page, Not(HasSubstr("url(")));
  EXPECT_THAT(page, Not(HasSubstr("<b>odd</b>")));  // the split's name escaped
  EXPECT_THAT(page, HasSubstr("&lt;b&gt;odd&lt;/b&gt; &amp; co"));
  EXPECT_THAT(page, HasSubstr("Why: the error breakdown"));
  EXPECT_EQ(std::count(page.begin(), page.end(), '\0'), 0);
  // Refused: writing over an input.
  ReportPageOptions over = o;
  over.out = o.score.pred_path + ".html";
  over.score.pred_path = over.out;
  EXPECT_ANY_THROW(RunReportPage(over));

  const std::string chromium = Chromium();
  if (chromium.empty()) {
    GTEST_SKIP() << "Chromium is not installed (scripts/install-deps.sh installs it): the page was not opened in a browser";
  }
  const std::string url = "file://" + fs::absolute(o.out).string();
  const std::string flags = " --headless --no-sandbox --disable-gpu --hide-scrollbars --no-first-run "
                            "--enable-logging=stderr --v=0 --virtual-time-budget=5000 ";
  const std::string log = (dir.path() / "chromium.log").string();
  const std::string dom = Shell(chromium + flags + "--dump-dom '" + url + "'", &log);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(dom, m, std::regex("data-decoded=\"(\\d+)/(\\d+)\""))) << "the page's load script did not run";
  EXPECT_EQ(m[1].str(), m[2].str()) << "images the browser could not decode";
  EXPECT_EQ(std::stoi(m[2].str()), 6);  // three thumbnails, three full-size pictures
  EXPECT_THAT(dom, Not(HasSubstr("<p class=\"bad\">")));
  const std::string console = testing::ReadFileBytes(log);
  EXPECT_THAT(console, Not(HasSubstr("Uncaught")));
  EXPECT_THAT(console, Not(::testing::ContainsRegex("CONSOLE.*(Error|error)")));
  // A screenshot that is not blank: the plots and pictures make the page far from one colour.
  const std::string shot = (dir.path() / "shot.png").string();
  Shell(chromium + flags + "--window-size=1280,2400 --screenshot='" + shot + "' '" + url + "'");
  const cv::Mat image = cv::imread(shot, cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty()) << "no screenshot";
  cv::Scalar mean, stddev;
  cv::meanStdDev(image, mean, stddev);
  EXPECT_GT(stddev[0] + stddev[1] + stddev[2], 30.0);
  // Blue bars, green curves and the pictures: more than a few distinct colours.
  cv::Mat small;
  cv::resize(image, small, cv::Size(160, 300), 0, 0, cv::INTER_AREA);
  std::set<int> colours;
  for (int y = 0; y < small.rows; ++y) {
    for (int x = 0; x < small.cols; ++x) {
      const cv::Vec3b p = small.at<cv::Vec3b>(y, x);
      colours.insert((p[0] >> 5) << 6 | (p[1] >> 5) << 3 | (p[2] >> 5));
    }
  }
  EXPECT_GT(colours.size(), 40u);
}

}  // namespace
}  // namespace avdet
