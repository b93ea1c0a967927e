#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "firmware/output/atomic_file.h"
#include "firmware/output/cloud_render.h"
#include "firmware/output/report.h"

namespace vantage::out {
namespace {

namespace fs = std::filesystem;

fs::path tempDir() {
  const fs::path p = fs::temp_directory_path() /
                     ("vantage_out_" +
                      std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

TEST(AtomicFile, WritesAndReplacesWithoutLeavingTemporaries) {
  const fs::path d = tempDir();
  const std::string f = (d / "sub" / "a.txt").string();
  writeFileAtomic(f, std::string_view("first"));
  EXPECT_EQ(readFile(f), "first");
  writeFileAtomic(f, std::string_view("second, longer"));
  EXPECT_EQ(readFile(f), "second, longer");
  int files = 0;
  for (const auto& e : fs::directory_iterator(d / "sub")) {
    (void)e;
    ++files;
  }
  EXPECT_EQ(files, 1);
  fs::remove_all(d);
}

TEST(AtomicFile, AFailingProducerLeavesTheOldFile) {
  const fs::path d = tempDir();
  const std::string f = (d / "b.txt").string();
  writeFileAtomic(f, std::string_view("kept"));
  EXPECT_THROW(writeFileAtomic(f,
                               [](std::ostream& o) {
                                 o << "partial";
                                 throw std::runtime_error("producer failed");
                               }),
               std::runtime_error);
  EXPECT_EQ(readFile(f), "kept");
  fs::remove_all(d);
}

TEST(AtomicFile, UnwritableTargetIsAnErrorNamingThePath) {
  try {
    writeFileAtomic("/proc/vantage_cannot/x.txt", std::string_view("x"));
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/proc/vantage_cannot"), std::string::npos) << e.what();
  }
}

TEST(Base64, EncodesRfc4648Vectors) {
  EXPECT_EQ(base64(""), "");
  EXPECT_EQ(base64("f"), "Zg==");
  EXPECT_EQ(base64("fo"), "Zm8=");
  EXPECT_EQ(base64("foo"), "Zm9v");
  EXPECT_EQ(base64("foobar"), "Zm9vYmFy");
}

TEST(CloudRender, DrawsPointsWhereTheCloudIs) {
  std::vector<Vec3f> pts;
  for (int i = 0; i < 2000; ++i) pts.emplace_back((i % 40) * 0.01f, (i / 40) * 0.01f, 0.0f);
  const cv::Mat im = renderCloud(pts);
  ASSERT_EQ(im.cols, 480);
  cv::Mat gray;
  cv::Mat diff;
  cv::absdiff(im, cv::Scalar(250, 250, 250), diff);
  cv::cvtColor(diff, gray, cv::COLOR_BGR2GRAY);
  const int drawn = cv::countNonZero(gray);
  EXPECT_GT(drawn, 2000);                       // the square is visible
  EXPECT_LT(drawn, im.cols * im.rows / 2);      // and not everywhere
  EXPECT_EQ(cv::countNonZero(gray.row(0)), 0);  // centred: empty border
}

TEST(Report, EmbedsFiguresImagesAndEscapesText) {
  const fs::path d = tempDir();
  cv::imwrite((d / "topdown.png").string(), cv::Mat(10, 10, CV_8UC3, cv::Scalar(0, 0, 255)));
  ReportData r;
  r.summary = {{"scene", "office"},      {"status", "complete"},   {"planner", "ours"},
               {"runtime_s", 326.1},     {"path_length_m", 197.6}, {"map_completeness", 0.953},
               {"vp_completeness", 1.0}, {"failure", nullptr}};
  r.topdown_png = "topdown.png";
  r.objects.push_back({3, "chair<x>", "", {"", ""}, 1234, true});
  r.events = {"1.0 exploring -> executing"};
  const std::string html = renderReportHtml(r, d.string());
  EXPECT_NE(html.find("data:image/png;base64,"), std::string::npos);
  EXPECT_NE(html.find("326.1 s"), std::string::npos);
  EXPECT_NE(html.find("95.3 %"), std::string::npos);
  EXPECT_NE(html.find("chair&lt;x&gt;"), std::string::npos);
  EXPECT_EQ(html.find("chair<x>"), std::string::npos);
  EXPECT_NE(html.find("exploring -&gt; executing"), std::string::npos);
  fs::remove_all(d);
}

}  // namespace
}  // namespace vantage::out

#include "firmware/output/sha256.h"

namespace vantage::out {
namespace {

TEST(Sha256, MatchesFips180Vectors) {
  EXPECT_EQ(sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  Sha256 h;
  for (int i = 0; i < 1000; ++i) h.update(std::string(1000, 'a'));
  EXPECT_EQ(h.hex(), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

}  // namespace
}  // namespace vantage::out
