// Pascal VOC XML as labelImg writes it: keys from the directory tree,
// difficult objects, class filtering, coordinates as given, and errors that
// name the file and the line.
#include "avdet/io/voc_reader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "avdet/core/error.h"
#include "avdet/io/coco_reader.h"
#include "test_util.h"

namespace avdet {
namespace {

using ::testing::HasSubstr;
using testing::ScratchDir;

// A set's boxes of one image as a plain vector, for comparisons.
using testing::BoxesOf;

using testing::KeyIndex;

struct Object {
  std::string name;
  int difficult;
  std::string xmin, ymin, xmax, ymax;
};

// A file as labelImg saves it.
std::string LabelImg(const std::string& folder, const std::string& filename,
                     const std::vector<Object>& objects) {
  std::string xml =
      "<annotation>\n"
      "\t<folder>" + folder + "</folder>\n"
      "\t<filename>" + filename + "</filename>\n"
      "\t<path>/data/freiburg/" + folder + "/" + filename + "</path>\n"
      "\t<source>\n"
      "\t\t<database>Unknown</database>\n"
      "\t</source>\n"
      "\t<size>\n"
      "\t\t<width>1920</width>\n"
      "\t\t<height>1080</height>\n"
      "\t\t<depth>3</depth>\n"
      "\t</size>\n"
      "\t<segmented>0</segmented>\n";
  for (const Object& o : objects) {
    xml += "\t<object>\n"
           "\t\t<name>" + o.name + "</name>\n"
           "\t\t<pose>Unspecified</pose>\n"
           "\t\t<truncated>0</truncated>\n"
           "\t\t<difficult>" + std::to_string(o.difficult) + "</difficult>\n"
           "\t\t<bndbox>\n"
           "\t\t\t<xmin>" + o.xmin + "</xmin>\n"
           "\t\t\t<ymin>" + o.ymin + "</ymin>\n"
           "\t\t\t<xmax>" + o.xmax + "</xmax>\n"
           "\t\t\t<ymax>" + o.ymax + "</ymax>\n"
           "\t\t</bndbox>\n"
           "\t</object>\n";
  }
  return xml + "</annotation>\n";
}

// A small tree of two scenes, one nested two levels, one file at the root,
// and files that are not annotations.
class VocTree : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_.Write("sceneB_handheld/img_000003_1620000000456.xml",
               LabelImg("sceneB_handheld", "img_000003_1620000000456.jpg",
                        {{"car", 0, "100", "200", "150", "260"}}));
    dir_.Write("sceneA/img_000012_1620000000123.xml",
               LabelImg("sceneA", "img_000012_1620000000123.jpg",
                        {{"car", 0, "10.5", "20", "110.5", "70"},
                         {"pedestrian", 0, "1", "2", "3", "4"},
                         {"truck", 1, "300", "400", "300", "450"}}));
    dir_.Write("seq/part1/img_000001_1620000000001.xml",
               LabelImg("part1", "img_000001_1620000000001.jpg", {}));
    dir_.Write("top.xml", LabelImg("images", "top.jpg", {{"van", 0, "0", "0", "5", "5"}}));
    dir_.Write("sceneA/img_000012_1620000000123.jpg", "not an annotation");
    dir_.Write("notes.txt", "<annotation></annotation>");
  }

  ScratchDir dir_;
};

TEST_F(VocTree, KeysAreRelativePathsWithoutExtension) {
  const GroundTruthSet gt = ReadVocDirectory(dir_.path().string());
  EXPECT_EQ(gt.source, GroundTruthSource::kVoc);
  EXPECT_EQ(gt.path, dir_.path().string());
  // Sorted by key; only the .xml files count.
  ASSERT_EQ(gt.images().size(), 4u);
  EXPECT_EQ(gt.images()[0].key, "sceneA/img_000012_1620000000123");
  EXPECT_EQ(gt.images()[0].scene, "sceneA");
  EXPECT_EQ(gt.images()[1].key, "sceneB_handheld/img_000003_1620000000456");
  EXPECT_EQ(gt.images()[1].scene, "sceneB_handheld");
  EXPECT_EQ(gt.images()[2].key, "seq/part1/img_000001_1620000000001");
  EXPECT_EQ(gt.images()[2].scene, "seq/part1");
  EXPECT_EQ(gt.images()[3].key, "top");
  EXPECT_EQ(gt.images()[3].scene, "");
  for (const ImageInfo& info : gt.images()) {
    EXPECT_FALSE(info.id.has_value()) << info.key;
    EXPECT_EQ(info.width, 1920) << info.key;
    EXPECT_EQ(info.height, 1080) << info.key;
  }
  EXPECT_EQ(KeyIndex(gt, "seq/part1/img_000001_1620000000001"), 2u);
  EXPECT_FALSE(gt.FindById(0).has_value());  // VOC images have no ids
  EXPECT_FALSE(gt.FindById(1).has_value());
}

TEST_F(VocTree, CoordinatesAreReadAsGivenAndDifficultIsIgnored) {
  const GroundTruthSet gt = ReadVocDirectory(dir_.path().string());
  ASSERT_EQ(gt.NumImages(), 4u);
  const auto& a = BoxesOf(gt, 0);
  ASSERT_EQ(a.size(), 3u);
  // x = xmin, y = ymin, w = xmax - xmin, h = ymax - ymin; no +1.
  EXPECT_EQ(a[0].box, (Box{10.5, 20, 100, 50}));
  EXPECT_FALSE(a[0].ignore);
  EXPECT_FALSE(a[0].crowd);
  EXPECT_EQ(a[0].score, 1.0);
  EXPECT_EQ(a[1].box, (Box{1, 2, 2, 2}));
  // Difficult: ignored, not a crowd region; zero width is legal.
  EXPECT_EQ(a[2].box, (Box{300, 400, 0, 50}));
  EXPECT_TRUE(a[2].ignore);
  EXPECT_FALSE(a[2].crowd);
  ASSERT_EQ(BoxesOf(gt, 1).size(), 1u);
  EXPECT_EQ(BoxesOf(gt, 1)[0].box, (Box{100, 200, 50, 60}));
  EXPECT_TRUE(BoxesOf(gt, 2).empty());
  EXPECT_EQ(gt.NumBoxes(), 5u);
}

TEST_F(VocTree, EveryObjectKeepsItsNameAsALabel) {
  const GroundTruthSet gt = ReadVocDirectory(dir_.path().string());
  // Names in order of first occurrence, files in key order.
  ASSERT_EQ(gt.class_names, (std::vector<std::string>{"car", "pedestrian", "truck", "van"}));
  ASSERT_EQ(BoxesOf(gt, 0).size(), 3u);
  EXPECT_EQ(gt.class_names[BoxesOf(gt, 0)[0].label], "car");
  EXPECT_EQ(gt.class_names[BoxesOf(gt, 0)[1].label], "pedestrian");
  EXPECT_EQ(gt.class_names[BoxesOf(gt, 0)[2].label], "truck");
  EXPECT_EQ(gt.class_names[BoxesOf(gt, 3)[0].label], "van");
}

TEST(VocFile, ReadsOneFileUnderTheGivenKey) {
  const ScratchDir dir;
  const std::string path = dir.Write(
      "x.xml", LabelImg("sceneC", "img_7.jpg", {{"car", 1, " 5 ", "6", "7.25", "8"}}));
  const VocImage image = ReadVocFile(path, "sceneC/img_7");
  EXPECT_EQ(image.info.key, "sceneC/img_7");
  EXPECT_EQ(image.info.scene, "sceneC");
  ASSERT_EQ(image.boxes.size(), 1u);
  // Whitespace around a number is allowed.
  EXPECT_EQ(image.boxes[0].box, (Box{5, 6, 2.25, 2}));
  EXPECT_TRUE(image.boxes[0].ignore);
}

TEST(VocFile, SizeAndDifficultAreOptional) {
  const ScratchDir dir;
  const std::string path = dir.Write("x.xml",
                                     "<annotation>\n"
                                     "  <object>\n"
                                     "    <name>car</name>\n"
                                     "    <bndbox><xmin>1</xmin><ymin>2</ymin>"
                                     "<xmax>3</xmax><ymax>4</ymax></bndbox>\n"
                                     "  </object>\n"
                                     "</annotation>\n");
  const VocImage image = ReadVocFile(path, "x");
  EXPECT_EQ(image.info.width, 0);
  EXPECT_EQ(image.info.height, 0);
  ASSERT_EQ(image.boxes.size(), 1u);
  EXPECT_EQ(image.boxes[0].box, (Box{1, 2, 2, 2}));
  EXPECT_FALSE(image.boxes[0].ignore);
}

// The same boxes written as VOC and as COCO read identically.
TEST(VocAndCoco, SameBoxesFromBothSources) {
  const std::string dir = testing::DataPath("conformance/case_05");
  const GroundTruthSet voc = ReadVocDirectory(dir + "/voc");
  const GroundTruthSet coco = ReadCocoGroundTruth(dir + "/gt_coco.json");
  // case_05/gt_coco.json: 12 images (000001..000012), 19 annotations.
  ASSERT_EQ(voc.images().size(), 12u);
  ASSERT_EQ(coco.images().size(), 12u);
  EXPECT_EQ(voc.NumBoxes(), 19u);
  EXPECT_EQ(coco.NumBoxes(), 19u);
  for (size_t i = 0; i < voc.images().size(); ++i) {
    const std::string& key = voc.images()[i].key;
    SCOPED_TRACE(key);
    ASSERT_TRUE(coco.FindByKey(key).has_value());
    const size_t j = KeyIndex(coco, key);
    EXPECT_EQ(voc.images()[i].width, coco.images()[j].width);
    EXPECT_EQ(voc.images()[i].height, coco.images()[j].height);
    ASSERT_EQ(BoxesOf(voc, i).size(), BoxesOf(coco, j).size());
    for (size_t k = 0; k < BoxesOf(voc, i).size(); ++k) {
      EXPECT_EQ(BoxesOf(voc, i)[k].box, BoxesOf(coco, j)[k].box);
      EXPECT_EQ(voc.class_names.at(BoxesOf(voc, i)[k].label), coco.class_names.at(BoxesOf(coco, j)[k].label));
    }
  }
  // One spot check by hand: annotation 1, image 2, bbox [733, 5, 273, 200],
  // is <xmin>733 <ymin>5 <xmax>1006 <ymax>205 in voc/000002.xml.
  ASSERT_FALSE(BoxesOf(voc, KeyIndex(voc, "000002")).empty());
  EXPECT_EQ(BoxesOf(voc, KeyIndex(voc, "000002"))[0].box, (Box{733, 5, 273, 200}));
}

// ---- Bad input: InputError naming the file and the line. ----

void ExpectXmlError(const std::string& path, const std::string& where,
                    const std::vector<std::string>& expected) {
  try {
    ReadVocFile(path, "key");
    ADD_FAILURE() << "no InputError for " << path;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.where(), where);
    const std::string what = e.what();
    EXPECT_THAT(what, HasSubstr(path));
    if (!where.empty()) {
      EXPECT_THAT(what, HasSubstr(where));
    }
    for (const std::string& s : expected) EXPECT_THAT(what, HasSubstr(s));
  }
}

TEST(VocErrors, MalformedXml) {
  const ScratchDir dir;
  // The end tag on line 3 does not match.
  const std::string path = dir.Write("bad.xml",
                                     "<annotation>\n"
                                     "  <object>\n"
                                     "    <name>car</nam>\n"
                                     "  </object>\n"
                                     "</annotation>\n");
  ExpectXmlError(path, "line 3", {"malformed XML"});
}

TEST(VocErrors, OneRootElementAndNothingAfterIt) {
  const ScratchDir dir;
  const std::string one = LabelImg("s", "a.jpg", {{"car", 0, "1", "2", "3", "4"}});
  // A second <annotation>: not read as if the first were the file.
  ExpectXmlError(dir.Write("two.xml", one + one), "line 27",
                 {"a second root element <annotation> after </annotation>", "one <annotation>"});
  ExpectXmlError(dir.Write("other.xml", "<x/>\n" + one), "line 1", {"a second root element <x> before <annotation>"});
  // Text after the root element.
  ExpectXmlError(dir.Write("text.xml", one + "trailing words\n"), "line 27", {"text outside the root element"});
  // Comments, a declaration and whitespace around the root are fine.
  const std::string ok = dir.Write("ok.xml", "<?xml version=\"1.0\"?>\n<!-- made by hand -->\n" + one + "\n<!-- end -->\n");
  EXPECT_EQ(ReadVocFile(ok, "k").boxes.size(), 1u);
  // An empty file still says so.
  ExpectXmlError(dir.Write("empty.xml", ""), "line 1", {"No document element"});
}

TEST(VocErrors, MissingBndbox) {
  const ScratchDir dir;
  // Reported at the <object> that lacks it, line 3.
  const std::string path = dir.Write("bad.xml",
                                     "<annotation>\n"
                                     "  <filename>a.jpg</filename>\n"
                                     "  <object>\n"
                                     "    <name>car</name>\n"
                                     "    <difficult>0</difficult>\n"
                                     "  </object>\n"
                                     "</annotation>\n");
  ExpectXmlError(path, "line 3", {"<object> has no <bndbox>"});
}

TEST(VocErrors, NonNumericCoordinate) {
  const ScratchDir dir;
  const std::string path = dir.Write("bad.xml",
                                     "<annotation>\n"
                                     "  <object>\n"
                                     "    <name>car</name>\n"
                                     "    <bndbox>\n"
                                     "      <xmin>ten</xmin>\n"
                                     "      <ymin>1</ymin>\n"
                                     "      <xmax>20</xmax>\n"
                                     "      <ymax>30</ymax>\n"
                                     "    </bndbox>\n"
                                     "  </object>\n"
                                     "</annotation>\n");
  ExpectXmlError(path, "line 5", {"<xmin>", "finite number", "\"ten\""});
}

TEST(VocErrors, MaxBelowMin) {
  const ScratchDir dir;
  // Reported at the <bndbox>, line 4.
  const std::string path = dir.Write("bad.xml",
                                     "<annotation>\n"
                                     "  <object>\n"
                                     "    <name>car</name>\n"
                                     "    <bndbox>\n"
                                     "      <xmin>50</xmin>\n"
                                     "      <ymin>1</ymin>\n"
                                     "      <xmax>20</xmax>\n"
                                     "      <ymax>30</ymax>\n"
                                     "    </bndbox>\n"
                                     "  </object>\n"
                                     "</annotation>\n");
  ExpectXmlError(path, "line 4", {"<xmax>", "less than <xmin>"});
  const std::string y = dir.Write("bad_y.xml",
                                  "<annotation>\n"
                                  "  <object>\n"
                                  "    <name>car</name>\n"
                                  "    <bndbox><xmin>1</xmin><ymin>40</ymin>"
                                  "<xmax>20</xmax><ymax>30</ymax></bndbox>\n"
                                  "  </object>\n"
                                  "</annotation>\n");
  ExpectXmlError(y, "line 4", {"<ymax>", "less than <ymin>"});
}

TEST(VocErrors, DifficultMustBeZeroOrOne) {
  const ScratchDir dir;
  const std::string path = dir.Write("bad.xml",
                                     "<annotation>\n"
                                     "  <object>\n"
                                     "    <name>car</name>\n"
                                     "    <difficult>2</difficult>\n"
                                     "    <bndbox><xmin>1</xmin><ymin>2</ymin>"
                                     "<xmax>3</xmax><ymax>4</ymax></bndbox>\n"
                                     "  </object>\n"
                                     "</annotation>\n");
  ExpectXmlError(path, "line 4", {"<difficult> must be 0 or 1"});
}

TEST(VocErrors, RootMustBeAnnotation) {
  const ScratchDir dir;
  // The wrong root element sits on line 2, after the declaration.
  const std::string path = dir.Write("bad.xml",
                                     "<?xml version=\"1.0\"?>\n"
                                     "<annotations>\n"
                                     "  <object><name>car</name></object>\n"
                                     "</annotations>\n");
  ExpectXmlError(path, "line 2", {"<annotation>"});
}

TEST(VocErrors, ErrorsInsideADirectoryNameTheFile) {
  const ScratchDir dir;
  dir.Write("sceneA/good.xml", LabelImg("sceneA", "good.jpg", {{"car", 0, "1", "2", "3", "4"}}));
  const std::string bad =
      dir.Write("sceneA/bad.xml", LabelImg("sceneA", "bad.jpg", {{"car", 0, "1", "2", "x", "4"}}));
  try {
    ReadVocDirectory(dir.path().string());
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), bad);
    // LabelImg(): 13 header lines, then <object>, <name>, <pose>, <truncated>,
    // <difficult>, <bndbox>, <xmin>, <ymin>: the first <xmax> is line 22.
    EXPECT_EQ(e.where(), "line 22");
    EXPECT_THAT(std::string(e.what()), HasSubstr("bad.xml"));
  }
}

TEST(VocErrors, EmptyDirectory) {
  const ScratchDir dir;
  try {
    ReadVocDirectory(dir.path().string());
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), dir.path().string());
    EXPECT_THAT(std::string(e.what()), HasSubstr(dir.path().string()));
    EXPECT_THAT(std::string(e.what()), HasSubstr("no .xml"));
  }
  // Files that are not .xml do not count.
  dir.Write("scene/img_1.jpg", "jpeg");
  EXPECT_THROW(ReadVocDirectory(dir.path().string()), InputError);
}

// Keys come from the paths under the folder given, links or not: a linked
// file keeps its own path, a linked scene folder is read under its own name,
// a link back up the tree and a link to nothing are errors.
TEST(VocLinks, KeysAreThePathsUnderTheFolderGiven) {
  namespace fs = std::filesystem;
  const ScratchDir elsewhere, dir;
  elsewhere.Write("store/other_name.xml", LabelImg("store", "x.jpg", {{"car", 0, "1", "2", "3", "4"}}));
  elsewhere.Write("scene_linked/img_2_200.xml", LabelImg("scene_linked", "y.jpg", {{"bus", 0, "1", "2", "5", "6"}}));
  dir.Write("scene_a/img_1_100.xml", LabelImg("scene_a", "z.jpg", {}));
  fs::create_symlink(elsewhere.path() / "store/other_name.xml", dir.path() / "scene_a/img_1_101.xml");
  fs::create_directory_symlink(elsewhere.path() / "scene_linked", dir.path() / "scene_b");
  const GroundTruthSet gt = ReadVocDirectory(dir.path().string());
  ASSERT_EQ(gt.NumImages(), 3u);
  EXPECT_EQ(gt.images()[0].key, "scene_a/img_1_100");
  EXPECT_EQ(gt.images()[1].key, "scene_a/img_1_101");  // the link's path, not "store/other_name"
  EXPECT_EQ(gt.images()[2].key, "scene_b/img_2_200");  // the linked folder, under the link's name
  EXPECT_EQ(gt.images()[2].scene, "scene_b");
  ASSERT_EQ(BoxesOf(gt, 2).size(), 1u);
}

TEST(VocLinks, LoopsAndLinksToNothingAreErrors) {
  namespace fs = std::filesystem;
  {
    const ScratchDir dir;
    dir.Write("scene_a/img_1_100.xml", LabelImg("scene_a", "z.jpg", {}));
    fs::create_directory_symlink(dir.path(), dir.path() / "scene_a/up");
    try {
      ReadVocDirectory(dir.path().string());
      ADD_FAILURE() << "no InputError for a loop";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), (dir.path() / "scene_a/up").string());
      EXPECT_THAT(std::string(e.what()), HasSubstr("symbolic link loop"));
    }
  }
  {
    const ScratchDir dir;
    dir.Write("scene_a/img_1_100.xml", LabelImg("scene_a", "z.jpg", {}));
    fs::create_directory_symlink(dir.path() / "gone", dir.path() / "scene_b");
    try {
      ReadVocDirectory(dir.path().string());
      ADD_FAILURE() << "no InputError for a link to nothing";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), (dir.path() / "scene_b").string());
      EXPECT_THAT(std::string(e.what()), HasSubstr("a symbolic link to nothing"));
    }
  }
}

// Names go into JSON outputs: a class name or a key that is not UTF-8 is
// refused where it is read, naming the file, not after the run's work.
TEST(VocErrors, NamesThatAreNotUtf8AreRefusedWhereRead) {
  {
    const ScratchDir dir;
    const std::string path = dir.Write("scene_a/img_1_100.xml", LabelImg("scene_a", "x.jpg", {{"caf\xe9", 0, "1", "2", "3", "4"}}));
    ExpectXmlError(path, "line 15", {"<name> is not UTF-8 text (\"caf\\xe9\")"});
    // Declared as Latin-1, the same bytes are read as the letters they are.
    const std::string declared = dir.Write("scene_a/img_1_101.xml", "<?xml version=\"1.0\" encoding=\"ISO-8859-1\"?>\n" +
                                           LabelImg("scene_a", "x.jpg", {{"caf\xe9", 0, "1", "2", "3", "4"}}));
    EXPECT_EQ(ReadVocFile(declared, "k").names.at(0), "caf\xc3\xa9");
  }
  {
    const ScratchDir dir;
    dir.Write("sc\xe8ne/img_1_100.xml", LabelImg("scene_a", "x.jpg", {}));
    try {
      ReadVocDirectory(dir.path().string());
      ADD_FAILURE() << "no InputError";
    } catch (const InputError& e) {
      EXPECT_THAT(std::string(e.what()), HasSubstr("sc\\xe8ne"));
      EXPECT_THAT(std::string(e.what()), HasSubstr("not UTF-8"));
    }
  }
}

TEST(VocErrors, NotADirectory) {
  const ScratchDir dir;
  const std::string missing = (dir.path() / "nowhere").string();
  try {
    ReadVocDirectory(missing);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), missing);
    EXPECT_THAT(std::string(e.what()), HasSubstr("directory"));
  }
}

}  // namespace
}  // namespace avdet
