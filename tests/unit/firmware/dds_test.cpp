#include "firmware/dds/dds_node.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "ros_types.h"
#include "tests/unit/dds_test_util.h"

namespace vantage::dds {
namespace {

using test::waitFor;

// A domain per test (ctest runs tests in parallel processes), away from domain 0 where a ROS 2
// system nearby would be.
DdsConfig loopback() {
  DdsConfig c;
  const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  c.domain_id = 100 + static_cast<int>(std::hash<std::string>{}(name) % 100);
  c.config_file = std::string(VANTAGE_SOURCE_DIR) + "/config/dds/loopback.xml";
  return c;
}

TEST(DdsTypes, UseRos2NamesSoRos2NodesMatch) {
  EXPECT_STREQ(nav_msgs_msg_dds__Odometry__desc.m_typename, "nav_msgs::msg::dds_::Odometry_");
  EXPECT_STREQ(geometry_msgs_msg_dds__Twist__desc.m_typename, "geometry_msgs::msg::dds_::Twist_");
  EXPECT_STREQ(sensor_msgs_msg_dds__PointCloud2__desc.m_typename,
               "sensor_msgs::msg::dds_::PointCloud2_");
  EXPECT_STREQ(sensor_msgs_msg_dds__CompressedImage__desc.m_typename,
               "sensor_msgs::msg::dds_::CompressedImage_");
  EXPECT_STREQ(nav_msgs_msg_dds__Path__desc.m_typename, "nav_msgs::msg::dds_::Path_");
  EXPECT_EQ(typeNameOf(topics::kCmdVel), "geometry_msgs::msg::dds_::Twist_");
  EXPECT_EQ(typeNameOf("nope"), "");
}

TEST(DdsNode, RejectsAMissingConfigFile) {
  DdsConfig c = loopback();
  c.config_file = "/nonexistent/cyclone.xml";
  EXPECT_THROW(Node n(c), std::runtime_error);
}

class DdsLoopback : public ::testing::Test {
 protected:
  DdsLoopback()
      : pub_(loopback(), TimeMapping{1'000'000'000}),
        sub_(loopback(), TimeMapping{1'000'000'000}) {}
  Node pub_;
  Node sub_;
};

TEST_F(DdsLoopback, OdometryRoundTripsWithStampAndCovariance) {
  std::mutex m;
  std::vector<Odometry> got;
  sub_.onOdometry([&](const Odometry& o) {
    std::lock_guard<std::mutex> lk(m);
    got.push_back(o);
  });
  Odometry o;
  o.stamp = 123'456'789;
  o.T_W_B = poseFromXyzRpy(1.5, -2.0, 0.1, 0.0, 0.0, 0.7);
  o.B_v = Vec3(0.8, 0.0, 0.0);
  o.B_w = Vec3(0.0, 0.0, 0.3);
  o.pose_covariance(0, 0) = 0.01;
  o.twist_covariance(5, 5) = 0.02;
  ASSERT_TRUE(waitFor([&] {
    pub_.publishOdometry(o);
    std::lock_guard<std::mutex> lk(m);
    return !got.empty();
  }));
  std::lock_guard<std::mutex> lk(m);
  const Odometry& r = got.front();
  EXPECT_EQ(r.stamp, o.stamp);
  EXPECT_TRUE(r.T_W_B.isApprox(o.T_W_B, 1e-12));
  EXPECT_DOUBLE_EQ(r.B_v.x(), 0.8);
  EXPECT_DOUBLE_EQ(r.B_w.z(), 0.3);
  EXPECT_DOUBLE_EQ(r.pose_covariance(0, 0), 0.01);
  EXPECT_DOUBLE_EQ(r.twist_covariance(5, 5), 0.02);
}

TEST_F(DdsLoopback, CmdVelStatusAndCommandArrive) {
  std::mutex m;
  std::vector<VelocityCommand> cmds;
  std::vector<StatusMessage> statuses;
  std::vector<std::string> commands;
  sub_.onCmdVel([&](const VelocityCommand& c) {
    std::lock_guard<std::mutex> lk(m);
    cmds.push_back(c);
  });
  sub_.onStatus([&](const StatusMessage& s) {
    std::lock_guard<std::mutex> lk(m);
    statuses.push_back(s);
  });
  sub_.onCommand([&](const std::string& c) {
    std::lock_guard<std::mutex> lk(m);
    commands.push_back(c);
  });
  StatusMessage st;
  st.mission_state = "exploring";
  st.saesm_state = "executing";
  st.map_completeness = 0.42;
  st.recoveries = 3;
  ASSERT_TRUE(waitFor([&] {
    pub_.publishCmdVel({0, 0.5, -0.25, 0.125});  // linear.x, angular.z, linear.y
    pub_.publishStatus(st);
    pub_.publishCommand("abort", 0);
    std::lock_guard<std::mutex> lk(m);
    return !cmds.empty() && !statuses.empty() && !commands.empty();
  }));
  std::lock_guard<std::mutex> lk(m);
  EXPECT_DOUBLE_EQ(cmds.front().v_mps, 0.5);
  EXPECT_DOUBLE_EQ(cmds.front().w_radps, -0.25);
  EXPECT_DOUBLE_EQ(cmds.front().vy_mps, 0.125);  // Spot's sideways step
  EXPECT_EQ(statuses.front().mission_state, "exploring");
  EXPECT_EQ(statuses.front().saesm_state, "executing");
  EXPECT_DOUBLE_EQ(statuses.front().map_completeness, 0.42);
  EXPECT_EQ(statuses.front().recoveries, 3u);
  EXPECT_EQ(commands.front(), "abort");
}

TEST_F(DdsLoopback, PointCloudAndImageRoundTrip) {
  std::mutex m;
  std::vector<StampedCloud> clouds;
  std::vector<CameraFrame> frames;
  sub_.onCloud(
      [&](const StampedCloud& c) {
        std::lock_guard<std::mutex> lk(m);
        clouds.push_back(c);
      },
      topics::kMap);
  sub_.onImage([&](const CameraFrame& f) {
    std::lock_guard<std::mutex> lk(m);
    frames.push_back(f);
  });
  StampedCloud cloud;
  cloud.stamp = 5;
  for (int i = 0; i < 1000; ++i) cloud.points.emplace_back(i * 0.01f, -1.0f, 2.0f);
  CameraFrame frame;
  frame.stamp = 7;
  frame.bgr = cv::Mat(88, 192, CV_8UC3, cv::Scalar(10, 200, 30));
  ASSERT_TRUE(waitFor([&] {
    pub_.publishCloud(cloud);
    pub_.publishImage(frame);
    std::lock_guard<std::mutex> lk(m);
    return !clouds.empty() && !frames.empty();
  }));
  std::lock_guard<std::mutex> lk(m);
  ASSERT_EQ(clouds.front().points.size(), 1000u);
  EXPECT_FLOAT_EQ(clouds.front().points[500].x(), 5.0f);
  EXPECT_EQ(clouds.front().frame_id, "map");
  EXPECT_EQ(clouds.front().stamp, 5);
  EXPECT_EQ(frames.front().bgr.cols, 192);
  EXPECT_EQ(frames.front().bgr.rows, 88);
  const cv::Vec3b px = frames.front().bgr.at<cv::Vec3b>(40, 100);
  EXPECT_NEAR(px[1], 200, 4);  // JPEG is lossy
}

// A detection with its mask (run-length encoded on the wire) and box across the panorama's
// seam arrives whole; one whose box leaves its image is rejected, not delivered.
TEST_F(DdsLoopback, DetectionsRoundTripAndABoxOutsideTheImageIsRejected) {
  std::mutex m;
  std::vector<std::pair<DetectionFrame, int>> got;
  sub_.onDetections([&](const DetectionFrame& f, int w, int h) {
    std::lock_guard<std::mutex> lk(m);
    got.push_back({f, w * 10000 + h});
  });
  DetectionFrame f;
  f.stamp = 9;
  Detection d;
  d.track_id = 4;
  d.label = "chair";
  d.score = 0.75f;
  d.box = cv::Rect(180, 10, 30, 20);  // wraps past x = 192
  d.mask = cv::Mat::zeros(20, 30, CV_8U);
  cv::circle(d.mask, cv::Point(15, 10), 8, cv::Scalar(255), -1);
  f.detections.push_back(d);
  ASSERT_TRUE(waitFor([&] {
    pub_.publishDetections(f, 192, 88);
    std::lock_guard<std::mutex> lk(m);
    return !got.empty();
  }));
  {
    std::lock_guard<std::mutex> lk(m);
    const DetectionFrame& r = got.front().first;
    EXPECT_EQ(got.front().second, 192 * 10000 + 88);
    EXPECT_EQ(r.stamp, 9);
    ASSERT_EQ(r.detections.size(), 1u);
    const Detection& e = r.detections[0];
    EXPECT_EQ(e.track_id, 4);
    EXPECT_EQ(e.label, "chair");
    EXPECT_FLOAT_EQ(e.score, 0.75f);
    EXPECT_EQ(e.box, d.box);
    ASSERT_EQ(e.mask.size(), d.mask.size());
    EXPECT_EQ(cv::countNonZero(e.mask != d.mask), 0);
  }
  const std::uint64_t rejected = sub_.rejected();
  DetectionFrame bad = f;
  bad.detections[0].box = cv::Rect(10, 80, 30, 20);  // below the 88-row image
  ASSERT_TRUE(waitFor([&] {
    pub_.publishDetections(bad, 192, 88);
    return sub_.rejected() > rejected;
  }));
  std::lock_guard<std::mutex> lk(m);
  for (const auto& g : got) EXPECT_EQ(g.first.detections[0].box, d.box);
}

}  // namespace
}  // namespace vantage::dds
