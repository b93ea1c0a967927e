// Camera frame sources: OpenCV image sequences and video files, and the shared frame checks.
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "drivers/camera/opencv_source.h"

namespace vantage::camera {
namespace {

namespace fs = std::filesystem;

CameraConfig smallCamera() {
  CameraConfig c;
  c.model.width = 64;
  c.model.height = 32;
  c.mount.z_m = 1.2;
  c.lidar_to_camera.z_m = -0.1;
  return c;
}

fs::path tempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("vantage_camera_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(CameraFrames, ImageSequenceFramesAreStampedByIndexAndRate) {
  const fs::path dir = tempDir("seq");
  for (int i = 0; i < 3; ++i) {
    cv::Mat img(32, 64, CV_8UC3, cv::Scalar(10 * i, 20, 30));
    char name[32];
    std::snprintf(name, sizeof(name), "img_%03d.png", i);
    ASSERT_TRUE(cv::imwrite((dir / name).string(), img));
  }
  OpenCvSourceConfig src;
  src.uri = (dir / "img_%03d.png").string();
  src.rate_hz = 2.0;
  src.start_time_ns = 5'000'000'000;
  OpenCvFrameSource s(src, smallCamera());
  EXPECT_FALSE(s.live());
  CameraFrame f;
  std::vector<TimeNs> stamps;
  std::vector<int> blue;
  while (s.read(f) == FrameStatus::Frame) {
    stamps.push_back(f.stamp);
    blue.push_back(f.bgr.at<cv::Vec3b>(0, 0)[0]);
    EXPECT_EQ(f.bgr.type(), CV_8UC3);
    EXPECT_EQ(f.model.width, 64);
    EXPECT_NEAR(f.T_B_C.translation().z(), 1.2, 1e-12);
  }
  EXPECT_EQ(stamps, (std::vector<TimeNs>{5'000'000'000, 5'500'000'000, 6'000'000'000}));
  EXPECT_EQ(blue, (std::vector<int>{0, 10, 20}));
  EXPECT_EQ(s.counters().frames, 3u);
  EXPECT_NEAR(s.config().T_C_S().translation().z(), -0.1, 1e-12);
  fs::remove_all(dir);
}

TEST(CameraFrames, VideoFileIsReadWithItsFrameRate) {
  const fs::path dir = tempDir("video");
  const std::string file = (dir / "pano.avi").string();
  cv::VideoWriter w(file, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 5.0, cv::Size(128, 64));
  if (!w.isOpened()) GTEST_SKIP() << "this OpenCV build cannot write MJPG video";
  for (int i = 0; i < 4; ++i) w.write(cv::Mat(64, 128, CV_8UC3, cv::Scalar(0, 50 * i, 0)));
  w.release();
  OpenCvSourceConfig src;
  src.uri = file;
  OpenCvFrameSource s(src, smallCamera());  // 128×64 frames into a 64×32 model: resized
  CameraFrame f;
  int n = 0;
  TimeNs last = -1;
  while (s.read(f) == FrameStatus::Frame) {
    EXPECT_EQ(f.bgr.cols, 64);
    EXPECT_EQ(f.bgr.rows, 32);
    if (n > 0) {
      EXPECT_EQ(f.stamp - last, 200'000'000);
    }
    last = f.stamp;
    ++n;
  }
  EXPECT_EQ(n, 4);
  EXPECT_EQ(s.counters().resized, 4u);
  fs::remove_all(dir);
}

TEST(CameraFrames, LoopingRecordingKeepsStampsIncreasing) {
  const fs::path dir = tempDir("loop");
  for (int i = 0; i < 2; ++i)
    ASSERT_TRUE(cv::imwrite((dir / ("f" + std::to_string(i) + ".png")).string(),
                            cv::Mat(32, 64, CV_8UC3, cv::Scalar(1, 2, 3))));
  OpenCvSourceConfig src;
  src.uri = (dir / "f%d.png").string();
  src.rate_hz = 10;
  src.loop = true;
  OpenCvFrameSource s(src, smallCamera());
  CameraFrame f;
  std::vector<TimeNs> stamps;
  for (int i = 0; i < 5; ++i) {
    ASSERT_EQ(s.read(f), FrameStatus::Frame);
    stamps.push_back(f.stamp);
  }
  EXPECT_EQ(stamps.back(), 400'000'000);
  fs::remove_all(dir);
}

TEST(CameraFrames, MissingFileIsAClearError) {
  OpenCvSourceConfig src;
  src.uri = "/nonexistent/video.mp4";
  try {
    OpenCvFrameSource s(src, smallCamera());
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/video.mp4"), std::string::npos);
  }
}

TEST(CameraFrames, RecognisesStreamUrlsAndSequences) {
  EXPECT_TRUE(OpenCvFrameSource::isStreamUrl("rtsp://192.168.80.3:554/live"));
  EXPECT_TRUE(OpenCvFrameSource::isStreamUrl("http://cam/stream.mjpg"));
  EXPECT_FALSE(OpenCvFrameSource::isStreamUrl("/data/run1.mp4"));
  EXPECT_FALSE(OpenCvFrameSource::isStreamUrl("file:///data/run1.mp4"));
  EXPECT_TRUE(OpenCvFrameSource::isImageSequence("frames/img_%04d.jpg"));
  EXPECT_FALSE(OpenCvFrameSource::isImageSequence("frames/img_0001.jpg"));
}

TEST(CameraFrames, MakeFrameConvertsGreyAndRejectsWrongSizeWhenAsked) {
  const CameraConfig cam = smallCamera();
  FrameSourceCounters k;
  CameraFrame f;
  EXPECT_TRUE(makeFrame(cv::Mat(32, 64, CV_8UC1, cv::Scalar(7)), 42, cam, false, f, k));
  EXPECT_EQ(f.bgr.type(), CV_8UC3);
  EXPECT_EQ(f.bgr.at<cv::Vec3b>(3, 3), cv::Vec3b(7, 7, 7));
  EXPECT_EQ(f.stamp, 42);
  EXPECT_FALSE(makeFrame(cv::Mat(30, 64, CV_8UC3), 43, cam, false, f, k));
  EXPECT_FALSE(makeFrame(cv::Mat(), 44, cam, true, f, k));
  EXPECT_FALSE(makeFrame(cv::Mat(32, 64, CV_32FC3), 45, cam, true, f, k));
  EXPECT_EQ(k.frames, 1u);
  EXPECT_EQ(k.converted, 1u);
  EXPECT_EQ(k.size_mismatch, 1u);
  EXPECT_EQ(k.read_failures, 2u);
  EXPECT_EQ(f.stamp, 42);  // rejected images leave the frame untouched
}

TEST(CameraFrames, FrameDoesNotAliasTheDecoderBuffer) {
  const CameraConfig cam = smallCamera();
  FrameSourceCounters k;
  CameraFrame f;
  cv::Mat img(32, 64, CV_8UC3, cv::Scalar(1, 1, 1));
  ASSERT_TRUE(makeFrame(img, 1, cam, true, f, k));
  img.setTo(cv::Scalar(9, 9, 9));
  EXPECT_EQ(f.bgr.at<cv::Vec3b>(0, 0), cv::Vec3b(1, 1, 1));
}

}  // namespace
}  // namespace vantage::camera
