#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "io/image_io.h"
#include "io/label_image.h"
#include "io/middlebury.h"
#include "io/pfm.h"
#include "testing.h"

namespace semap {
namespace {

using testing::ErrorOf;

using testing::ScratchDir;

TEST(ImageIo, WritesAtomicallyAndRoundTrips16Bit) {
  ScratchDir dir;
  cv::Mat image(37, 53, CV_16UC1);
  cv::randu(image, 0, 65535);
  WriteImage(dir / "a.png", image);
  const cv::Mat back = ReadImage(dir / "a.png");
  ASSERT_EQ(back.type(), CV_16UC1);
  EXPECT_EQ(cv::norm(back, image, cv::NORM_INF), 0);
  EXPECT_EQ(ReadImageSize(dir / "a.png"), cv::Size(53, 37));
  // Only the target is left in the folder: no temporary files.
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), {}), 1);
}

TEST(ImageIo, MissingEmptyAndTruncatedFilesAreErrors) {
  ScratchDir dir;
  EXPECT_NE(ErrorOf([&] { ReadImage(dir / "none.png"); }).find("file not found"),
            std::string::npos);
  testing::WriteFile(dir / "empty.png", "");
  EXPECT_NE(ErrorOf([&] { ReadImage(dir / "empty.png"); }).find("empty file"), std::string::npos);
  cv::Mat image(100, 100, CV_8UC3);
  cv::randu(image, 0, 255);
  WriteImage(dir / "full.png", image);
  const std::string bytes = testing::ReadFile(dir / "full.png");
  for (size_t keep : {bytes.size() - 1, bytes.size() / 2, size_t{20}}) {
    testing::WriteFile(dir / "cut.png", bytes.substr(0, keep));
    const std::string e = ErrorOf([&] { ReadImage(dir / "cut.png"); });
    EXPECT_NE(e.find("cut.png: "), std::string::npos) << keep;
    EXPECT_NE(e.find("truncated"), std::string::npos) << e;
  }
  testing::WriteFile(dir / "text.png", "hello, not an image");
  EXPECT_NE(ErrorOf([&] { ReadImage(dir / "text.png"); }).find("cannot decode"), std::string::npos);
}

// A PNG whose header claims 100000 x 4 pixels is refused, naming the file, before anything is
// decoded or allocated (OpenCV would throw from inside a worker thread).
TEST(ImageIo, ListImageFilesSortsTheImagesAndSkipsEverythingElse) {
  testing::ScratchDir dir;
  const cv::Mat pixel(1, 1, CV_8UC1, cv::Scalar(7));
  for (const char* name : {"b.png", "a.JPG", "c.pgm", ".b.tmp-1f.png"}) {
    WriteImage(dir / name, pixel);
  }
  testing::WriteFile(dir / "notes.txt", "not an image");
  std::filesystem::create_directories(dir / "sub.png");  // a folder, whatever its name
  const std::vector<std::filesystem::path> files = ListImageFiles(dir.path());
  ASSERT_EQ(files.size(), 3u);
  EXPECT_EQ(files[0].filename(), "a.JPG");  // byte order: upper case first
  EXPECT_EQ(files[1].filename(), "b.png");
  EXPECT_EQ(files[2].filename(), "c.pgm");
  EXPECT_NE(testing::ErrorOf([&] { ListImageFiles(dir / "none"); }).find("is not a folder"),
            std::string::npos);
  std::filesystem::create_directories(dir / "empty");
  testing::WriteFile(dir / "empty" / ".hidden.png", "x");
  EXPECT_NE(testing::ErrorOf([&] { ListImageFiles(dir / "empty"); }).find("no images"),
            std::string::npos);
}

TEST(ImageIo, AnAbsurdPngHeaderIsRefusedBeforeDecoding) {
  ScratchDir dir;
  WriteImage(dir / "ok.png", cv::Mat(4, 4, CV_8UC1, cv::Scalar(7)));
  std::string bytes = testing::ReadFile(dir / "ok.png");
  ASSERT_EQ(bytes.substr(12, 4), "IHDR");
  bytes[16] = 0, bytes[17] = 1, bytes[18] = static_cast<char>(0x86),
  bytes[19] = static_cast<char>(0xA0);
  testing::WriteFile(dir / "huge.png", bytes);
  for (const auto& read : std::vector<std::function<void()>>{
           [&] { ReadImage(dir / "huge.png"); }, [&] { ReadImageSize(dir / "huge.png"); }}) {
    const std::string error = ErrorOf(read);
    EXPECT_NE(error.find("huge.png"), std::string::npos) << error;
    EXPECT_NE(error.find("claims 100000x4 pixels"), std::string::npos) << error;
  }
}

// A PFM that ends in or right after its header, or with a non-finite scale, is refused:
// without the final newline the reader once read pixels from past the end.
TEST(Pfm, AFileEndingInItsHeaderIsTruncated) {
  ScratchDir dir;
  const auto error = [&](const char* text) {
    testing::WriteFile(dir / "d.pfm", text);
    return ErrorOf([&] { ReadPfm(dir / "d.pfm"); });
  };
  EXPECT_NE(error("Pf\n4 2\n-1.0").find("d.pfm: truncated PFM: the file ends in its header"),
            std::string::npos);
  EXPECT_NE(error("Pf\n4 2\n-1.0\n").find("d.pfm: truncated PFM: expected 32 bytes"),
            std::string::npos);
  EXPECT_NE(error("Pf\n4 2\ninf\n").find("d.pfm:"), std::string::npos);  // no scale parsed
}

TEST(Pfm, RoundTripKeepsRowOrderAndSpecialValues) {
  ScratchDir dir;
  cv::Mat depth(3, 4, CV_32FC1);
  for (int i = 0; i < 12; ++i) depth.at<float>(i) = 0.25f * i;
  depth.at<float>(0, 1) = INFINITY;
  WritePfm(dir / "d.pfm", depth);
  const cv::Mat back = ReadPfm(dir / "d.pfm");
  ASSERT_EQ(back.size(), depth.size());
  EXPECT_EQ(std::memcmp(back.data, depth.data, 12 * sizeof(float)), 0);
  const std::string bytes = testing::ReadFile(dir / "d.pfm");
  testing::WriteFile(dir / "t.pfm", bytes.substr(0, bytes.size() - 4));
  EXPECT_NE(ErrorOf([&] { ReadPfm(dir / "t.pfm"); }).find("truncated PFM"), std::string::npos);
  testing::WriteFile(dir / "t.pfm", "P6\n1 1\n255\n");
  EXPECT_NE(ErrorOf([&] { ReadPfm(dir / "t.pfm"); }).find("not a PFM"), std::string::npos);
}

TEST(Middlebury, RealMotorcycle) {
  SEMAP_REQUIRE_SHARED_DATA("middlebury/motorcycle/disp0.pfm");
  const auto dir = testing::SharedDataDir() / "middlebury/motorcycle";
  const MiddleburyCalib calib = ReadMiddleburyCalib(dir / "calib.txt");
  EXPECT_EQ(calib.width, 741);
  EXPECT_EQ(calib.height, 500);
  EXPECT_DOUBLE_EQ(calib.cam0(0, 0), 994.978);
  EXPECT_DOUBLE_EQ(calib.doffs, 31.086);
  EXPECT_DOUBLE_EQ(calib.baseline_mm, 193.001);
  const cv::Mat disparity = ReadPfm(dir / "disp0.pfm");
  ASSERT_EQ(disparity.size(), cv::Size(741, 500));
  int known = 0;
  float max_disparity = 0;
  for (int i = 0; i < disparity.rows * disparity.cols; ++i) {
    const float d = disparity.at<float>(i);
    if (std::isfinite(d)) {
      ++known;
      max_disparity = std::max(max_disparity, d);
    }
  }
  // Most pixels are known and disparities stay within ndisp.
  EXPECT_GT(known, disparity.rows * disparity.cols * 0.8);
  EXPECT_LE(max_disparity, calib.ndisp);
  // Upright storage: the top rows of the motorcycle scene are far (small disparity) compared
  // with the bottom rows (the floor, close to the camera).
  auto band_mean = [&](int row0, int row1) {
    double sum = 0;
    int n = 0;
    for (int r = row0; r < row1; ++r) {
      for (int c = 0; c < disparity.cols; ++c) {
        const float d = disparity.at<float>(r, c);
        if (std::isfinite(d)) sum += d, ++n;
      }
    }
    return sum / std::max(n, 1);
  };
  EXPECT_LT(band_mean(0, 100), band_mean(400, 500));
}

TEST(Middlebury, MalformedCalib) {
  ScratchDir dir;
  testing::WriteFile(dir / "calib.txt", "cam0=[1 0 2; 0 1 2]\ncam1=[1 0 2; 0 1 2; 0 0 1]\n");
  EXPECT_NE(ErrorOf([&] { ReadMiddleburyCalib(dir / "calib.txt"); }).find("line 1 (cam0)"),
            std::string::npos);
  testing::WriteFile(dir / "calib.txt", "cam0=[1 0 2; 0 1 2; 0 0 1]\ncam1=[1 0 2; 0 1 2; 0 0 1]\n");
  EXPECT_NE(ErrorOf([&] { ReadMiddleburyCalib(dir / "calib.txt"); }).find("missing 'doffs='"),
            std::string::npos);
  // Issue 21's accepted garbage and hang: the disparity range, sizes and principal point.
  const auto with = [&](const std::string& cam0, const std::string& extra) {
    testing::WriteFile(dir / "calib.txt",
                       "cam0=" + cam0 + "\ncam1=" + cam0 + "\ndoffs=0\nbaseline=193\n" + extra);
    return ErrorOf([&] { ReadMiddleburyCalib(dir / "calib.txt"); });
  };
  const std::string cam = "[3997 0 1176; 0 3997 1011; 0 0 1]";
  const std::string size = "width=2964\nheight=1988\n";
  EXPECT_EQ(with(cam, size + "ndisp=280\n"), "no error");
  for (const char* ndisp : {"100000", "-64", "2147483647", "12.5"}) {
    EXPECT_NE(with(cam, size + "ndisp=" + ndisp + "\n")
                  .find("(ndisp): " + std::string(ndisp) + " is not a whole number in 0..2964"),
              std::string::npos)
        << ndisp;
  }
  EXPECT_NE(with(cam, "width=0\nheight=1988\n").find("(width)"), std::string::npos);
  EXPECT_NE(with("[3997 0 nan; 0 3997 1011; 0 0 1]", size).find("finite"), std::string::npos);
  EXPECT_NE(with("[3997 0 5000; 0 3997 1011; 0 0 1]", size).find("principal point"),
            std::string::npos);
}

TEST(LabelImage, ColourAndIndexRoundTrip) {
  ScratchDir dir;
  const LabelSet set = LabelSet::Load("road13");
  cv::Mat ids(20, 30, CV_8UC1);
  for (int i = 0; i < ids.rows * ids.cols; ++i) ids.at<uint8_t>(i) = i % 14 == 13 ? 255 : i % 14;
  WriteImage(dir / "c.png", ColorizeLabels(ids, set));
  WriteImage(dir / "i.png", ids);
  EXPECT_EQ(cv::norm(ReadLabelColorImage(dir / "c.png", set), ids, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(ReadLabelIndexImage(dir / "i.png", set), ids, cv::NORM_INF), 0);
}

TEST(LabelImage, UnknownColourNamesPixelAndColour) {
  ScratchDir dir;
  const LabelSet set = LabelSet::Load("road13");
  cv::Mat colors(4, 5, CV_8UC3, cv::Scalar(128, 64, 128));  // road in BGR
  colors.at<cv::Vec3b>(2, 3) = cv::Vec3b(1, 2, 3);
  WriteImage(dir / "c.png", colors);
  const std::string e = ErrorOf([&] { ReadLabelColorImage(dir / "c.png", set); });
  EXPECT_NE(e.find("c.png: pixel (x=3, y=2) has colour RGB(3,2,1)"), std::string::npos) << e;
  const cv::Mat ids = ReadLabelColorImage(dir / "c.png", set, UnknownColor::kVoid);
  EXPECT_EQ(ids.at<uint8_t>(2, 3), 255);
  EXPECT_EQ(ids.at<uint8_t>(0, 0), set.IdOfOrThrow("road"));
  cv::Mat bad_ids(2, 2, CV_8UC1, cv::Scalar(40));
  WriteImage(dir / "i.png", bad_ids);
  EXPECT_NE(ErrorOf([&] { ReadLabelIndexImage(dir / "i.png", set); }).find("label id 40"),
            std::string::npos);
}

TEST(LabelImage, RealCamVidAnnotationsAndPalette) {
  SEMAP_REQUIRE_SHARED_DATA("camvid/trainannot");
  const LabelSet set = LabelSet::Load("camvid11");
  const auto dir = testing::SharedDataDir() / "camvid";
  int checked = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir / "trainannot")) {
    const cv::Mat ids = ReadLabelIndexImage(entry.path(), set);
    EXPECT_EQ(ids.size(), cv::Size(480, 360));
    if (++checked == 5) break;
  }
  EXPECT_EQ(checked, 5);
  // The palette strip holds the class colours at their indices.
  const cv::Mat palette = cv::imread((dir / "palette11.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(palette.empty());
  for (const Label& l : set.classes()) {
    const cv::Vec3b bgr = palette.at<cv::Vec3b>(0, l.id);
    EXPECT_EQ((Rgb{bgr[2], bgr[1], bgr[0]}), l.color) << l.name;
  }
}

}  // namespace
}  // namespace semap
