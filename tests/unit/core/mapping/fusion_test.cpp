#include "core/mapping/fusion.h"

#include <gtest/gtest.h>

#include <random>

#include "tests/unit/core/mapping/synthetic_scene.h"

namespace vantage::mapping {
namespace {

constexpr TimeNs kT0 = 1 * kNsPerSec;
constexpr TimeNs kSweep = 100 * kNsPerMs;

PanoramaModel camera() {
  PanoramaModel cam;
  cam.width = 960;
  cam.height = 440;
  return cam;
}

// A planar patch of points (normal x) centred at c: (2n+1)² points spaced `step`.
std::vector<Vec3f> patch(const Vec3& c, int n, double step) {
  std::vector<Vec3f> out;
  for (int i = -n; i <= n; ++i) {
    for (int j = -n; j <= n; ++j) out.push_back((c + Vec3(0, i * step, j * step)).cast<float>());
  }
  return out;
}

// A scan that measured the given world points, one column each, column k at time times[k],
// from the body poses T_W_B_at(t).
LidarScan scanOf(const std::vector<Vec3f>& W_pts, const std::vector<TimeNs>& times,
                 const std::function<Pose3(TimeNs)>& T_W_B_at, const Pose3& T_B_S) {
  LidarScan scan;
  scan.resize(1, static_cast<int>(W_pts.size()));
  for (std::size_t k = 0; k < W_pts.size(); ++k) {
    scan.column_valid[k] = 1;
    scan.column_time_ns[k] = times[k];
    const Pose3 T_S_W = (T_W_B_at(times[k]) * T_B_S).inverse();
    scan.S_points[k] = (T_S_W * W_pts[k].cast<double>()).cast<float>();
    scan.range_m[k] = scan.S_points[k].norm();
  }
  return scan;
}

std::vector<TimeNs> spreadOverSweep(std::size_t n) {
  std::vector<TimeNs> t(n);
  for (std::size_t k = 0; k < n; ++k)
    t[k] = kT0 + kSweep * static_cast<TimeNs>(k) / std::max<std::size_t>(1, n - 1);
  return t;
}

struct Rig {
  Pose3 T_B_S = poseFromXyzRpy(0, 0, 0.6, 0, 0, 0);
  Pose3 T_B_C = poseFromXyzRpy(0.05, 0, 0.45, 0, 0, 0);
  PanoramaModel cam = camera();
  FusionConfig config;
  Rig() {
    config.dbscan = DbscanConfig{0.1, 4};
    config.min_points = 10;
  }
};

CameraFrame frameAt(TimeNs t, const Rig& rig) {
  CameraFrame f;
  f.stamp = t;
  f.model = rig.cam;
  f.T_B_C = rig.T_B_C;
  return f;
}

TEST(Fusion, GathersThePointsInsideTheMaskOnly) {
  Rig rig;
  const auto object = patch(Vec3(3.0, 0.0, 0.5), 10, 0.02);  // 441 points
  auto all = object;
  const auto outside = patch(Vec3(3.0, 1.0, 0.5), 3, 0.02);  // 49 points, 18° to the left
  all.insert(all.end(), outside.begin(), outside.end());
  const auto still = [](TimeNs) { return Pose3::Identity(); };
  const PoseHistory poses = synth::staticPoses(Pose3::Identity(), 0, 2 * kNsPerSec);
  const RegisteredScan scan =
      registerScan(scanOf(all, spreadOverSweep(all.size()), still, rig.T_B_S), poses, rig.T_B_S);
  ASSERT_EQ(scan.size(), all.size());

  const TimeNs t = kT0 + kSweep / 2;
  DetectionFrame dets{t, {synth::boxDetection(object, rig.T_B_C, rig.cam, "chair")}};
  const FusionResult r = fuse(scan, frameAt(t, rig), dets, poses, rig.config);
  ASSERT_EQ(r.status, FusionStatus::Ok) << r.message;
  ASSERT_EQ(r.measurements.size(), 1u);
  const Measurement& z = r.measurements[0];
  EXPECT_EQ(z.gathered_points, 441);
  ASSERT_EQ(z.W_points.size(), 441u);
  for (const Vec3f& p : z.W_points) {
    EXPECT_NEAR(p.x(), 3.0, 1e-4);
    EXPECT_LE(std::abs(p.y()), 0.2 + 1e-4);
  }
  EXPECT_EQ(z.label, "chair");
  EXPECT_EQ(z.stamp, t);
  EXPECT_EQ(z.mask_area_px, z.box.area());
  EXPECT_TRUE(z.T_W_C.isApprox(rig.T_B_C));
  // The depth grid holds the camera range of the object behind the box centre.
  const auto depth = z.depth.at(z.box.x + z.box.width / 2.0, z.box.y + z.box.height / 2.0);
  ASSERT_TRUE(depth.has_value());
  EXPECT_NEAR(*depth, (Vec3(3.0, 0.0, 0.5) - rig.T_B_C.translation()).norm(), 0.03);
}

TEST(Fusion, DropsPointsBelowTheGround) {
  Rig rig;
  const auto object = patch(Vec3(3.0, 0.0, 0.5), 10, 0.02);
  std::vector<Vec3f> floor;
  for (int i = 0; i < 10; ++i) {
    for (int j = -5; j <= 5; ++j) floor.emplace_back(2.8f + 0.02f * i, 0.02f * j, 0.02f);
  }
  auto all = object;
  all.insert(all.end(), floor.begin(), floor.end());
  const auto still = [](TimeNs) { return Pose3::Identity(); };
  const PoseHistory poses = synth::staticPoses(Pose3::Identity(), 0, 2 * kNsPerSec);
  const RegisteredScan scan =
      registerScan(scanOf(all, spreadOverSweep(all.size()), still, rig.T_B_S), poses, rig.T_B_S);
  const TimeNs t = kT0;
  // The mask covers the object and the floor in front of it (a sloppy mask).
  DetectionFrame dets{t, {synth::boxDetection(all, rig.T_B_C, rig.cam, "chair")}};
  const FusionResult r = fuse(scan, frameAt(t, rig), dets, poses, rig.config);
  ASSERT_EQ(r.status, FusionStatus::Ok) << r.message;
  ASSERT_EQ(r.measurements.size(), 1u);
  const Measurement& z = r.measurements[0];
  EXPECT_EQ(z.gathered_points, static_cast<int>(all.size()));
  EXPECT_EQ(z.W_points.size(), object.size());
  EXPECT_DOUBLE_EQ(z.ground_z_m, 0.05);
  for (const Vec3f& p : z.W_points) EXPECT_GE(p.z(), 0.05f);
}

// A detection that gives no measurement says why, with its counts (the pipeline logs it).
TEST(Fusion, SaysWhyADetectionGaveNoMeasurement) {
  Rig rig;
  const auto still = [](TimeNs) { return Pose3::Identity(); };
  const PoseHistory poses = synth::staticPoses(Pose3::Identity(), 0, 2 * kNsPerSec);
  const TimeNs t = kT0;
  // Only the floor under the mask: every point lies in the ground band.
  std::vector<Vec3f> floor;
  for (int i = 0; i < 10; ++i) {
    for (int j = -5; j <= 5; ++j) floor.emplace_back(2.8f + 0.02f * i, 0.02f * j, 0.02f);
  }
  const RegisteredScan low = registerScan(
      scanOf(floor, spreadOverSweep(floor.size()), still, rig.T_B_S), poses, rig.T_B_S);
  Detection det = synth::boxDetection(floor, rig.T_B_C, rig.cam, "chair");
  det.track_id = 7;
  const FusionResult r = fuse(low, frameAt(t, rig), DetectionFrame{t, {det}}, poses, rig.config);
  ASSERT_EQ(r.status, FusionStatus::Ok) << r.message;
  EXPECT_TRUE(r.measurements.empty());
  ASSERT_EQ(r.unmeasured.size(), 1u);
  EXPECT_EQ(r.unmeasured[0].track_id, 7);
  EXPECT_EQ(r.unmeasured[0].label, "chair");
  EXPECT_STREQ(r.unmeasured[0].reason, "too few points under the mask");
  EXPECT_EQ(r.unmeasured[0].gathered, static_cast<int>(floor.size()));
  EXPECT_EQ(r.unmeasured[0].above, 0);
  // A board under the mask: measured, and nothing is reported.
  const auto board = patch(Vec3(3.0, 0.0, 0.5), 10, 0.02);
  const RegisteredScan ok = registerScan(
      scanOf(board, spreadOverSweep(board.size()), still, rig.T_B_S), poses, rig.T_B_S);
  const FusionResult r1 =
      fuse(ok, frameAt(t, rig),
           DetectionFrame{t, {synth::boxDetection(board, rig.T_B_C, rig.cam, "chair")}}, poses,
           rig.config);
  EXPECT_EQ(r1.measurements.size(), 1u);
  EXPECT_TRUE(r1.unmeasured.empty());
  // Fewer points in the cluster than a measurement needs.
  rig.config.min_points = 1000;
  const FusionResult r2 =
      fuse(ok, frameAt(t, rig),
           DetectionFrame{t, {synth::boxDetection(board, rig.T_B_C, rig.cam, "chair")}}, poses,
           rig.config);
  ASSERT_EQ(r2.unmeasured.size(), 1u);
  EXPECT_STREQ(r2.unmeasured[0].reason, "too few points under the mask");
  EXPECT_EQ(r2.unmeasured[0].above, static_cast<int>(board.size()));
}

// The points of `pts` the LiDAR at `sensor` sees past a solid square patch of half size `half`
// centred at c (normal x): what the patch hides is not measured.
std::vector<Vec3f> notHiddenBy(const std::vector<Vec3f>& pts, const Vec3& sensor, const Vec3& c,
                               double half) {
  std::vector<Vec3f> out;
  for (const Vec3f& pf : pts) {
    const Vec3 p = pf.cast<double>();
    const double t = (c.x() - sensor.x()) / (p.x() - sensor.x());
    const Vec3 q = sensor + t * (p - sensor);
    const bool hidden = t > 0 && t < 1 && std::abs(q.y() - c.y()) <= half + 1e-9 &&
                        std::abs(q.z() - c.z()) <= half + 1e-9;
    if (!hidden) out.push_back(pf);
  }
  return out;
}

TEST(Fusion, KeepsTheClusterNearestTheCamera) {
  Rig rig;
  const auto object = patch(Vec3(3.0, 0.0, 0.5), 10, 0.02);  // 441 points at 3 m
  // 961 points at 4.5 m, behind, less what the object hides from the LiDAR.
  const auto wall = notHiddenBy(patch(Vec3(4.5, 0.0, 0.5), 15, 0.02), rig.T_B_S.translation(),
                                Vec3(3.0, 0.0, 0.5), 0.2);
  ASSERT_LT(wall.size(), 961u);
  auto all = object;
  all.insert(all.end(), wall.begin(), wall.end());
  const auto still = [](TimeNs) { return Pose3::Identity(); };
  const PoseHistory poses = synth::staticPoses(Pose3::Identity(), 0, 2 * kNsPerSec);
  const RegisteredScan scan =
      registerScan(scanOf(all, spreadOverSweep(all.size()), still, rig.T_B_S), poses, rig.T_B_S);
  const TimeNs t = kT0;
  DetectionFrame dets{t, {synth::boxDetection(object, rig.T_B_C, rig.cam, "chair")}};
  const FusionResult r = fuse(scan, frameAt(t, rig), dets, poses, rig.config);
  ASSERT_EQ(r.measurements.size(), 1u);
  const Measurement& z = r.measurements[0];
  EXPECT_GT(z.gathered_points, 441);  // wall points behind the object fall in the mask too
  ASSERT_EQ(z.W_points.size(), 441u);
  for (const Vec3f& p : z.W_points) EXPECT_NEAR(p.x(), 3.0, 1e-4);
}

// An object seen from afar whose far part is split from its near part by a sampling gap (a
// seat seen at a grazing angle): the gap is small against the range, so both parts are kept;
// a wall 1.5 m behind is not (KeepsTheClusterNearestTheCamera).
TEST(Fusion, KeepsTheObjectsFarPartAcrossASamplingGap) {
  Rig rig;
  const auto near_part = patch(Vec3(4.0, 0.0, 0.5), 6, 0.02);  // 169 points at 4 m
  const auto far_part = patch(Vec3(4.2, 0.0, 0.5), 6, 0.02);   // 0.2 m behind: a gap > ε
  auto all = near_part;
  all.insert(all.end(), far_part.begin(), far_part.end());
  const auto still = [](TimeNs) { return Pose3::Identity(); };
  const PoseHistory poses = synth::staticPoses(Pose3::Identity(), 0, 2 * kNsPerSec);
  const RegisteredScan scan =
      registerScan(scanOf(all, spreadOverSweep(all.size()), still, rig.T_B_S), poses, rig.T_B_S);
  const TimeNs t = kT0;
  DetectionFrame dets{t, {synth::boxDetection(all, rig.T_B_C, rig.cam, "chair")}};
  // 0.06 × 4 m = 0.24 m of link distance bridges the 0.2 m gap.
  const FusionResult r = fuse(scan, frameAt(t, rig), dets, poses, rig.config);
  ASSERT_EQ(r.measurements.size(), 1u);
  EXPECT_EQ(r.measurements[0].W_points.size(), all.size());
  // Without linking, the paper's rule alone: the nearest cluster.
  rig.config.link_per_m = 0.0;
  const FusionResult r0 = fuse(scan, frameAt(t, rig), dets, poses, rig.config);
  ASSERT_EQ(r0.measurements.size(), 1u);
  EXPECT_EQ(r0.measurements[0].W_points.size(), near_part.size());
}

TEST(Fusion, LinksClustersTransitivelyAndLeavesNoiseOut) {
  // Clusters 0, 1, 2 in a row 0.3 m apart, 3 far away; one noise point next to cluster 0.
  std::vector<Vec3f> pts = {{0, 0, 0}, {0.3f, 0, 0}, {0.6f, 0, 0}, {3, 0, 0}, {0.05f, 0, 0}};
  DbscanResult db;
  db.labels = {0, 1, 2, 3, kNoise};
  db.core = {1, 1, 1, 1, 0};
  db.clusters = 4;
  EXPECT_EQ(linkedClusters(pts, db, 0, 0.35), (std::vector<bool>{true, true, true, false}));
  EXPECT_EQ(linkedClusters(pts, db, 0, 0.25), (std::vector<bool>{true, false, false, false}));
  EXPECT_EQ(linkedClusters(pts, db, 3, 0.35), (std::vector<bool>{false, false, false, true}));
  EXPECT_EQ(linkedClusters(pts, db, 0, 0.0), (std::vector<bool>{true, false, false, false}));
}

// Pixel columns whose centre ray passes between camera-frame lateral offsets y0 < y1 at depth
// x (the columns a thin upright at that depth covers in the camera's picture).
std::vector<int> columnsCovered(const PanoramaModel& cam, double x, double y0, double y1) {
  std::vector<int> cols;
  for (int c = 0; c < cam.width; ++c) {
    const double az = kPi - 2.0 * kPi * (c + 0.5) / cam.width;  // Eq. 1 inverted, centre ray
    if (std::cos(az) <= 0) continue;
    const double y = x * std::tan(az);
    if (y >= y0 && y <= y1) cols.push_back(c);
  }
  return cols;
}

// A vertical plane of points (normal x) at depth x over y0..y1, z0..z1, spaced `step`.
std::vector<Vec3f> upright(double x, double y0, double y1, double z0, double z1, double step) {
  std::vector<Vec3f> out;
  for (double y = y0; y <= y1 + 1e-9; y += step) {
    for (double z = z0; z <= z1 + 1e-9; z += step) out.emplace_back(x, y, z);
  }
  return out;
}

// A stud in front of the object: the camera sees the object on both sides of it, and the
// stud's returns that fall in the edge pixels (whose centre rays pass just beside the stud)
// land in the mask — the nearest cluster, which the paper's rule alone would take for the
// object. The rest of the stud, just outside the mask, gives the sliver away.
TEST(Fusion, TakesTheObjectNotTheSliverOfAnOccluderInFrontOfIt) {
  Rig rig;
  const Vec3 cam = rig.T_B_C.translation();
  // Object: a 0.8 × 0.6 m board 3 m ahead; stud: 6 cm wide, 1.95 m ahead of the camera.
  const double x_obj = 3.0, x_stud = 2.0, half_stud = 0.03;
  std::vector<Vec3f> object;
  for (const Vec3f& p : upright(x_obj, -0.4, 0.4, 0.2, 0.8, 0.02)) {
    // What the stud hides from the LiDAR is not measured.
    const Vec3 s(0, 0, 0.6);
    const double y_at_stud = s.y() + (p.y() - s.y()) * (x_stud - s.x()) / (p.x() - s.x());
    if (std::abs(y_at_stud) > half_stud) object.push_back(p);
  }
  const auto stud = upright(x_stud, -half_stud, half_stud, 0.0, 1.2, 0.004);
  auto all = object;
  all.insert(all.end(), stud.begin(), stud.end());
  const auto still = [](TimeNs) { return Pose3::Identity(); };
  const PoseHistory poses = synth::staticPoses(Pose3::Identity(), 0, 2 * kNsPerSec);
  const RegisteredScan scan =
      registerScan(scanOf(all, spreadOverSweep(all.size()), still, rig.T_B_S), poses, rig.T_B_S);
  const TimeNs t = kT0;
  Detection det = synth::boxDetection(object, rig.T_B_C, rig.cam, "window_frame");
  // The mask: the board's box less the columns the stud covers in the picture.
  const auto covered =
      columnsCovered(rig.cam, x_stud - cam.x(), -half_stud - cam.y(), half_stud - cam.y());
  ASSERT_GE(covered.size(), 3u);
  for (int c : covered) {
    const int lx = c - det.box.x;
    if (lx >= 0 && lx < det.mask.cols) det.mask.col(lx).setTo(0);
  }
  DetectionFrame dets{t, {det}};
  const FusionResult r = fuse(scan, frameAt(t, rig), dets, poses, rig.config);
  ASSERT_EQ(r.measurements.size(), 1u);
  const Measurement& z = r.measurements[0];
  EXPECT_GE(z.unsupported_clusters, 1);
  ASSERT_GE(z.W_points.size(), object.size() / 2);
  for (const Vec3f& p : z.W_points) EXPECT_NEAR(p.x(), x_obj, 1e-4);
  // The sliver is there: without the test, the nearest cluster is the stud's.
  rig.config.min_mask_share = 0.0;
  const FusionResult r0 = fuse(scan, frameAt(t, rig), dets, poses, rig.config);
  ASSERT_EQ(r0.measurements.size(), 1u);
  ASSERT_FALSE(r0.measurements[0].W_points.empty());
  EXPECT_NEAR(r0.measurements[0].W_points.front().x(), x_stud, 1e-4);
  // With the board hidden altogether, the sliver is all there is: no measurement, and why.
  rig.config.min_mask_share = 0.4;
  const RegisteredScan stud_only =
      registerScan(scanOf(stud, spreadOverSweep(stud.size()), still, rig.T_B_S), poses, rig.T_B_S);
  const FusionResult r1 = fuse(stud_only, frameAt(t, rig), dets, poses, rig.config);
  EXPECT_TRUE(r1.measurements.empty());
  ASSERT_EQ(r1.unmeasured.size(), 1u);
  EXPECT_STREQ(r1.unmeasured[0].reason, "every cluster rejected");
  EXPECT_GE(r1.unmeasured[0].unsupported, 1);
  EXPECT_EQ(r1.unmeasured[0].best, 0);
}

// A bar three pixels wide in front of a wall: its own returns just outside the mask (the
// half-pixel band on each side) do not make it fail the mask-share test.
TEST(Fusion, KeepsAThinBarWhoseMaskIsAFewPixelsWide) {
  Rig rig;
  const Vec3 cam = rig.T_B_C.translation();
  const double x_bar = 2.5;
  // Three columns of the picture at the bar's depth.
  const double px_m = 2.0 * kPi * (x_bar - cam.x()) / rig.cam.width;
  const auto bar = upright(x_bar, -1.5 * px_m, 1.5 * px_m, 0.2, 1.2, 0.004);
  const auto wall = upright(3.5, -0.6, 0.6, 0.1, 1.4, 0.02);
  auto all = bar;
  all.insert(all.end(), wall.begin(), wall.end());
  const auto still = [](TimeNs) { return Pose3::Identity(); };
  const PoseHistory poses = synth::staticPoses(Pose3::Identity(), 0, 2 * kNsPerSec);
  const RegisteredScan scan =
      registerScan(scanOf(all, spreadOverSweep(all.size()), still, rig.T_B_S), poses, rig.T_B_S);
  const TimeNs t = kT0;
  Detection det = synth::boxDetection(bar, rig.T_B_C, rig.cam, "window_frame", 4);
  // The mask: the columns whose centre ray hits the bar.
  det.mask.setTo(0);
  const auto hit =
      columnsCovered(rig.cam, x_bar - cam.x(), -1.5 * px_m - cam.y(), 1.5 * px_m - cam.y());
  ASSERT_GE(hit.size(), 2u);
  for (int c : hit) {
    const int lx = c - det.box.x;
    if (lx >= 0 && lx < det.mask.cols) det.mask.col(lx).setTo(255);
  }
  DetectionFrame dets{t, {det}};
  const FusionResult r = fuse(scan, frameAt(t, rig), dets, poses, rig.config);
  ASSERT_EQ(r.measurements.size(), 1u);
  const Measurement& z = r.measurements[0];
  // (The wall behind, seen around the bar, fails the test; the bar does not.)
  EXPECT_GE(z.W_points.size(), bar.size() / 2);
  for (const Vec3f& p : z.W_points) EXPECT_NEAR(p.x(), x_bar, 1e-4);
}

// A sweep of `rows` × 1024 columns that measured each world point of `hits` at its (row,
// column), from a sensor standing still at identity × T_B_S; every other pixel of the valid
// columns returned nothing.
struct Hit {
  int row, col;
  Vec3f W_p;
};
LidarScan imageScan(int rows, const std::vector<Hit>& hits, const Pose3& T_B_S) {
  constexpr int kCols = 1024;
  LidarScan scan;
  scan.resize(rows, kCols);
  for (int c = 0; c < kCols; ++c) {
    scan.column_valid[c] = 1;
    scan.column_time_ns[c] = kT0 + kSweep * c / kCols;
  }
  const Pose3 T_S_W = T_B_S.inverse();
  for (const Hit& h : hits) {
    const std::size_t i = scan.index(h.row, h.col);
    scan.S_points[i] = (T_S_W * h.W_p.cast<double>()).cast<float>();
    scan.range_m[i] = scan.S_points[i].norm();
  }
  return scan;
}

// The returns of a LiDAR at `s` looking along +x (1024 columns, rings as far apart; rays cast
// one by one, first hit wins) at a wire-mesh fence at x_fence — vertical wires of 8 mm every
// 0.1 m, held by a 5 cm rail at 1 m — with a board 0.3 m wide, 1 m tall at x_board behind it
// (an arm's link in its fenced cell). `board` gets the returns on the board.
std::vector<Hit> fenceAndBoard(const Vec3& s, double x_fence, double x_board, int& rows,
                               std::vector<Vec3f>& board) {
  const double wire_half = 0.004, pitch = 0.1;
  std::vector<Hit> hits;
  const double step = 2.0 * kPi / 1024;
  const int half_rows = 40;
  rows = 2 * half_rows + 1;
  for (int c = -80; c <= 80; ++c) {
    for (int r = 0; r < rows; ++r) {
      const double az = c * step, el = (half_rows - r) * step;
      const Vec3 d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      const int col = (c + 1024) % 1024;
      const Vec3 at_fence = s + (x_fence - s.x()) / d.x() * d;
      const double u = at_fence.y() / pitch - std::floor(at_fence.y() / pitch);  // in [0, 1)
      const bool wire = std::min(u, 1.0 - u) * pitch <= wire_half;
      const bool rail = at_fence.z() >= 1.0 && at_fence.z() <= 1.05;
      if ((wire || rail) && at_fence.z() > 0.0 && at_fence.z() < 2.0) {
        hits.push_back({r, col, at_fence.cast<float>()});
        continue;
      }
      const Vec3 at_board = s + (x_board - s.x()) / d.x() * d;
      if (std::abs(at_board.y()) <= 0.15 && at_board.z() >= 0.1 && at_board.z() <= 1.1) {
        hits.push_back({r, col, at_board.cast<float>()});
        board.push_back(at_board.cast<float>());
        continue;
      }
      hits.push_back({r, col, (s + (12.0 - s.x()) / d.x() * d).cast<float>()});  // far wall
    }
  }
  return hits;
}

// The camera sees the board through the fence (the wires are thinner than a pixel), so the
// mask covers the board and the wires in front of it. With the board within the effective
// range it is the object; with the board past it, the LiDAR's returns from the board are not
// gathered and the wires are all that is left under the mask: the nearest cluster, a plane
// filling the mask that passes the mask-share test. What gives them away is the returns the
// rays bring back from behind them, in range or not.
void expectTheObjectBehindTheFence(double x_fence) {
  Rig rig;
  ASSERT_EQ(rig.config.max_range_m, 8.0);
  const PoseHistory poses = synth::staticPoses(Pose3::Identity(), 0, 2 * kNsPerSec);
  const TimeNs t = kT0;
  // The board at x_board behind the fence, fused with `config`; `board` gets its returns.
  const auto fuseBehindFence = [&](double x_board, const FusionConfig& config,
                                   std::vector<Vec3f>& board) {
    int rows = 0;
    const auto hits = fenceAndBoard(rig.T_B_S.translation(), x_fence, x_board, rows, board);
    const RegisteredScan scan = registerScan(imageScan(rows, hits, rig.T_B_S), poses, rig.T_B_S);
    DetectionFrame dets{t, {synth::boxDetection(board, rig.T_B_C, rig.cam, "robot_arm")}};
    return fuse(scan, frameAt(t, rig), dets, poses, config);
  };
  {
    std::vector<Vec3f> board;
    const FusionResult r = fuseBehindFence(4.5, rig.config, board);
    ASSERT_EQ(r.measurements.size(), 1u);
    const Measurement& z = r.measurements[0];
    ASSERT_GE(z.W_points.size(), board.size() / 2);
    for (const Vec3f& p : z.W_points) EXPECT_NEAR(p.x(), 4.5, 1e-3);
  }
  std::vector<Vec3f> board;
  const FusionResult r = fuseBehindFence(9.0, rig.config, board);
  for (const Measurement& z : r.measurements) {
    EXPECT_GE(z.see_through_clusters, 1);
    for (const Vec3f& p : z.W_points) EXPECT_GT(p.x(), x_fence + 0.1);
  }
  // Without the test the fence is taken for the object.
  FusionConfig without = rig.config;
  without.see_through_share = 0.0;
  std::vector<Vec3f> board0;
  const FusionResult r0 = fuseBehindFence(9.0, without, board0);
  ASSERT_EQ(r0.measurements.size(), 1u);
  ASSERT_FALSE(r0.measurements[0].W_points.empty());
  for (const Vec3f& p : r0.measurements[0].W_points) EXPECT_NEAR(p.x(), x_fence, 1e-3);
}

// Close by (0.6 m), a wire spans two or three columns and is still thin.
TEST(Fusion, TakesTheObjectBehindAWireMeshFenceNeverTheFence) {
  for (const double x_fence : {1.5, 0.6}) {
    SCOPED_TRACE("fence at x = " + std::to_string(x_fence));
    expectTheObjectBehindTheFence(x_fence);
  }
}

// A fence close by, where the wires span more than one column: a one-column test (width 0)
// takes it for the object.
TEST(Fusion, AWireCloseBySpansSeveralColumnsAndIsStillThin) {
  Rig rig;
  const PoseHistory poses = synth::staticPoses(Pose3::Identity(), 0, 2 * kNsPerSec);
  const double x_fence = 0.6;
  int rows = 0;
  std::vector<Vec3f> board;
  const auto hits = fenceAndBoard(rig.T_B_S.translation(), x_fence, 9.0, rows, board);
  const RegisteredScan scan = registerScan(imageScan(rows, hits, rig.T_B_S), poses, rig.T_B_S);
  DetectionFrame dets{kT0, {synth::boxDetection(board, rig.T_B_C, rig.cam, "robot_arm")}};
  FusionConfig one_column = rig.config;
  one_column.see_through_width_m = 0.0;
  const FusionResult r = fuse(scan, frameAt(kT0, rig), dets, poses, one_column);
  ASSERT_EQ(r.measurements.size(), 1u);
  ASSERT_FALSE(r.measurements[0].W_points.empty());
  for (const Vec3f& p : r.measurements[0].W_points) EXPECT_NEAR(p.x(), x_fence, 1e-3);
}

// A solid object close by, in front of a wall: the LiDAR, 0.15 m above the camera, sees the
// wall past the object's top edge where the camera sees the object, and the wall's returns
// fall in the mask. In the LiDAR's own image the object is solid: it is not see-through.
TEST(Fusion, ASolidObjectCloseByIsNotSeeThrough) {
  Rig rig;
  const Vec3 s = rig.T_B_S.translation();
  std::vector<Hit> hits;
  std::vector<Vec3f> object;
  const double step = 2.0 * kPi / 1024;
  const int half_rows = 60, rows = 2 * half_rows + 1;
  for (int c = -120; c <= 120; ++c) {
    for (int r = 0; r < rows; ++r) {
      const double az = c * step, el = (half_rows - r) * step;
      const Vec3 d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      const int col = (c + 1024) % 1024;
      // A traffic cone's size, 0.9 m away: 0.3 m wide, 0.7 m tall.
      const Vec3 at_obj = s + (0.9 - s.x()) / d.x() * d;
      if (std::abs(at_obj.y()) <= 0.15 && at_obj.z() >= 0.05 && at_obj.z() <= 0.7) {
        hits.push_back({r, col, at_obj.cast<float>()});
        object.push_back(at_obj.cast<float>());
        continue;
      }
      hits.push_back({r, col, (s + (4.0 - s.x()) / d.x() * d).cast<float>()});  // the wall
    }
  }
  const PoseHistory poses = synth::staticPoses(Pose3::Identity(), 0, 2 * kNsPerSec);
  const RegisteredScan scan = registerScan(imageScan(rows, hits, rig.T_B_S), poses, rig.T_B_S);
  const TimeNs t = kT0;
  // The mask: the object as the camera sees it (the same surface, from the camera).
  std::vector<Vec3f> seen;
  for (double y = -0.15; y <= 0.15 + 1e-9; y += 0.005) {
    for (double z = 0.05; z <= 0.7 + 1e-9; z += 0.005) seen.emplace_back(0.9, y, z);
  }
  DetectionFrame dets{t, {synth::boxDetection(seen, rig.T_B_C, rig.cam, "traffic_cone", 0)}};
  const FusionResult r = fuse(scan, frameAt(t, rig), dets, poses, rig.config);
  ASSERT_EQ(r.measurements.size(), 1u);
  const Measurement& z = r.measurements[0];
  EXPECT_GT(z.gathered_points, static_cast<int>(object.size()) / 2);
  EXPECT_EQ(z.see_through_clusters, 0);
  ASSERT_GE(z.W_points.size(), object.size() / 2);
  for (const Vec3f& p : z.W_points) EXPECT_NEAR(p.x(), 0.9, 1e-3);
}

TEST(Fusion, RespectsTheTimeTolerance) {
  Rig rig;
  rig.config.time_tolerance_ms = 50;
  const auto object = patch(Vec3(3.0, 0.0, 0.5), 10, 0.02);
  const auto still = [](TimeNs) { return Pose3::Identity(); };
  const PoseHistory poses = synth::staticPoses(Pose3::Identity(), 0, 3 * kNsPerSec);
  const RegisteredScan scan = registerScan(
      scanOf(object, spreadOverSweep(object.size()), still, rig.T_B_S), poses, rig.T_B_S);
  ASSERT_EQ(scan.t_begin_ns, kT0);
  ASSERT_EQ(scan.t_end_ns, kT0 + kSweep);
  const auto fuseAt = [&](TimeNs t) {
    DetectionFrame dets{t, {synth::boxDetection(object, rig.T_B_C, rig.cam, "chair")}};
    return fuse(scan, frameAt(t, rig), dets, poses, rig.config);
  };
  EXPECT_EQ(fuseAt(kT0 + kSweep / 2).status, FusionStatus::Ok);
  EXPECT_EQ(fuseAt(kT0 + kSweep + 40 * kNsPerMs).status, FusionStatus::Ok);
  EXPECT_EQ(fuseAt(kT0 - 50 * kNsPerMs).status, FusionStatus::Ok);
  const FusionResult late = fuseAt(kT0 + kSweep + 60 * kNsPerMs);
  EXPECT_EQ(late.status, FusionStatus::TimeMismatch);
  EXPECT_TRUE(late.measurements.empty());
  EXPECT_NE(late.message.find("60.0"), std::string::npos) << late.message;
  EXPECT_EQ(fuseAt(kT0 - 51 * kNsPerMs).status, FusionStatus::TimeMismatch);
}

TEST(Fusion, PlacesEachPointWithThePoseAtItsColumnTime) {
  Rig rig;
  // The robot drives at 2 m/s sideways during the sweep: 0.2 m of motion.
  const auto moving = [](TimeNs t) {
    return poseFromXyzRpy(0.0, 2.0 * toSec(t - kT0), 0.0, 0.0, 0.0, 0.0);
  };
  PoseHistory poses;
  for (TimeNs t = kT0 - 100 * kNsPerMs; t <= kT0 + 300 * kNsPerMs; t += 10 * kNsPerMs) {
    poses.push(t, moving(t));
  }
  const auto object = patch(Vec3(3.0, 0.1, 0.5), 10, 0.02);
  const LidarScan raw = scanOf(object, spreadOverSweep(object.size()), moving, rig.T_B_S);
  const RegisteredScan scan = registerScan(raw, poses, rig.T_B_S);
  ASSERT_EQ(scan.size(), object.size());
  double max_err = 0.0;
  for (std::size_t i = 0; i < object.size(); ++i) {
    max_err = std::max(max_err, static_cast<double>((scan.W_points[i] - object[i]).norm()));
  }
  EXPECT_LT(max_err, 1e-4);
  // A single pose for the whole sweep would be up to 0.1 m off.
  const Pose3 T_W_S_mid = moving(kT0 + kSweep / 2) * rig.T_B_S;
  const double naive_err =
      (T_W_S_mid * raw.S_points.front().cast<double>() - object.front().cast<double>()).norm();
  EXPECT_GT(naive_err, 0.09);

  const TimeNs t = kT0 + kSweep;  // the frame is taken at the end of the sweep
  const Pose3 T_W_C = moving(t) * rig.T_B_C;
  DetectionFrame dets{t, {synth::boxDetection(object, T_W_C, rig.cam, "chair")}};
  const FusionResult r = fuse(scan, frameAt(t, rig), dets, poses, rig.config);
  ASSERT_EQ(r.status, FusionStatus::Ok) << r.message;
  ASSERT_EQ(r.measurements.size(), 1u);
  EXPECT_EQ(r.measurements[0].W_points.size(), object.size());
  EXPECT_TRUE(r.measurements[0].T_W_C.isApprox(T_W_C, 1e-9));
}

// A camera slower than the LiDAR: the robot drives towards an object while the rings sweep
// over it, an earlier sweep hitting its lower half, the frame's own sweep its upper half. Fused
// with both, the measurement has the whole object; the frame's time is checked against the
// first sweep only.
TEST(Fusion, GathersTheObjectFromEarlierSweepsToo) {
  Rig rig;
  const auto moving = [](TimeNs t) {
    return poseFromXyzRpy(0.9 * toSec(t - kT0), 0.0, 0.0, 0.0, 0.0, 0.0);
  };
  PoseHistory poses;
  for (TimeNs t = kT0 - 100 * kNsPerMs; t <= kT0 + 800 * kNsPerMs; t += 10 * kNsPerMs) {
    poses.push(t, moving(t));
  }
  const auto object = patch(Vec3(3.5, 0.0, 0.5), 10, 0.02);  // 441 points, 0.4 m square
  std::vector<Vec3f> lower, upper;
  for (const Vec3f& p : object) (p.z() < 0.5f ? lower : upper).push_back(p);
  const auto sweepAt = [&](const std::vector<Vec3f>& pts, TimeNs t0) {
    std::vector<TimeNs> times(pts.size());
    for (std::size_t k = 0; k < pts.size(); ++k) {
      times[k] = t0 + kSweep * static_cast<TimeNs>(k) / static_cast<TimeNs>(pts.size() - 1);
    }
    return registerScan(scanOf(pts, times, moving, rig.T_B_S), poses, rig.T_B_S);
  };
  const RegisteredScan earlier = sweepAt(lower, kT0);           // 0.4 s before the frame
  const RegisteredScan own = sweepAt(upper, kT0 + 4 * kSweep);  // covers the frame
  const TimeNs t = kT0 + 4 * kSweep + kSweep / 2;
  const Pose3 T_W_C = moving(t) * rig.T_B_C;
  DetectionFrame dets{t, {synth::boxDetection(object, T_W_C, rig.cam, "chair")}};

  const RegisteredScan* const both[] = {&own, &earlier};
  const FusionResult r = fuse(both, frameAt(t, rig), dets, poses, rig.config);
  ASSERT_EQ(r.status, FusionStatus::Ok) << r.message;
  ASSERT_EQ(r.measurements.size(), 1u);
  EXPECT_EQ(r.measurements[0].W_points.size(), object.size());
  const FusionResult r1 = fuse(own, frameAt(t, rig), dets, poses, rig.config);
  ASSERT_EQ(r1.measurements.size(), 1u);
  EXPECT_EQ(r1.measurements[0].W_points.size(), upper.size());
  // The earlier sweep first: 0.4 s off the frame, beyond the 50 ms tolerance.
  const RegisteredScan* const late_first[] = {&earlier, &own};
  EXPECT_EQ(fuse(late_first, frameAt(t, rig), dets, poses, rig.config).status,
            FusionStatus::TimeMismatch);
  EXPECT_EQ(fuse(std::span<const RegisteredScan* const>{}, frameAt(t, rig), dets, poses, rig.config)
                .status,
            FusionStatus::BadInput);
}

TEST(Fusion, ProjectsThroughTheLidarToCameraExtrinsic) {
  Rig rig;
  rig.T_B_C = poseFromXyzRpy(0.0, 0.0, 0.6, 0.0, 0.0, kPi / 2);  // camera faces the body's left
  const auto object = patch(Vec3(3.0, 0.0, 0.6), 4, 0.02);       // straight ahead of the body
  const auto still = [](TimeNs) { return Pose3::Identity(); };
  const PoseHistory poses = synth::staticPoses(Pose3::Identity(), 0, 2 * kNsPerSec);
  const RegisteredScan scan = registerScan(
      scanOf(object, spreadOverSweep(object.size()), still, rig.T_B_S), poses, rig.T_B_S);
  // In C the object is at (0, -3, 0): Eq. 1 gives I_x = W (π/2 + π) / 2π = 0.75 W, Eq. 2 the
  // principal row.
  const Detection right = synth::boxDetection(object, rig.T_B_C, rig.cam, "chair");
  EXPECT_NEAR(right.box.x + right.box.width / 2.0, 0.75 * rig.cam.width, 2.0);
  EXPECT_NEAR(right.box.y + right.box.height / 2.0, rig.cam.y0(), 2.0);
  Detection wrong = right;  // where an identity extrinsic would put it: I_x = W / 2
  wrong.box.x = rig.cam.width / 2 - right.box.width / 2;
  const TimeNs t = kT0;
  const FusionResult hit =
      fuse(scan, frameAt(t, rig), DetectionFrame{t, {right}}, poses, rig.config);
  ASSERT_EQ(hit.measurements.size(), 1u);
  EXPECT_EQ(hit.measurements[0].W_points.size(), object.size());
  const FusionResult miss =
      fuse(scan, frameAt(t, rig), DetectionFrame{t, {wrong}}, poses, rig.config);
  EXPECT_TRUE(miss.measurements.empty());
}

TEST(Fusion, GathersAnObjectAcrossThePanoramaSeam) {
  Rig rig;
  rig.T_B_C = poseFromXyzRpy(0.0, 0.0, 0.6, 0.0, 0.0, 0.0);
  const auto object = patch(Vec3(-3.0, 0.0, 0.6), 8, 0.02);  // behind: azimuth ±180°
  const auto still = [](TimeNs) { return Pose3::Identity(); };
  const PoseHistory poses = synth::staticPoses(Pose3::Identity(), 0, 2 * kNsPerSec);
  const RegisteredScan scan = registerScan(
      scanOf(object, spreadOverSweep(object.size()), still, rig.T_B_S), poses, rig.T_B_S);
  const Detection d = synth::boxDetection(object, rig.T_B_C, rig.cam, "chair");
  ASSERT_GT(d.box.x + d.box.width, rig.cam.width) << "the box must wrap for this test";
  const FusionResult r = fuse(scan, frameAt(kT0, rig), DetectionFrame{kT0, {d}}, poses, rig.config);
  ASSERT_EQ(r.measurements.size(), 1u);
  EXPECT_EQ(r.measurements[0].W_points.size(), object.size());
  EXPECT_EQ(r.measurements[0].image.empty(), true);  // no picture in this frame
}

TEST(Fusion, IgnoresUntargetedLabelsUnsureDetectionsAndMismatchedStamps) {
  Rig rig;
  rig.config.labels = {"chair"};
  rig.config.min_detection_score = 0.5;
  const auto object = patch(Vec3(3.0, 0.0, 0.5), 10, 0.02);
  const auto still = [](TimeNs) { return Pose3::Identity(); };
  const PoseHistory poses = synth::staticPoses(Pose3::Identity(), 0, 2 * kNsPerSec);
  const RegisteredScan scan = registerScan(
      scanOf(object, spreadOverSweep(object.size()), still, rig.T_B_S), poses, rig.T_B_S);
  Detection table = synth::boxDetection(object, rig.T_B_C, rig.cam, "table");
  Detection unsure = synth::boxDetection(object, rig.T_B_C, rig.cam, "chair");
  unsure.score = 0.3f;
  const FusionResult r =
      fuse(scan, frameAt(kT0, rig), DetectionFrame{kT0, {table, unsure}}, poses, rig.config);
  EXPECT_EQ(r.status, FusionStatus::Ok);
  EXPECT_EQ(r.detections_used, 0);
  EXPECT_TRUE(r.measurements.empty());
  const FusionResult bad =
      fuse(scan, frameAt(kT0, rig), DetectionFrame{kT0 + 1, {unsure}}, poses, rig.config);
  EXPECT_EQ(bad.status, FusionStatus::BadInput);
  const FusionResult no_pose =
      fuse(scan, frameAt(kT0, rig), DetectionFrame{kT0, {unsure}}, PoseHistory{}, rig.config);
  EXPECT_EQ(no_pose.status, FusionStatus::NoPose);
}

TEST(Fusion, ProjectorMatchesThePanoramaModel) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  for (const char* vertical : {"equirectangular", "cylindrical"}) {
    PanoramaModel cam = camera();
    cam.vertical = vertical;
    const PanoramaProjector fast(cam);
    int in_image = 0;
    for (int i = 0; i < 20000; ++i) {
      const Vec3 p(u(rng), u(rng), 0.3 * u(rng));
      const auto a = cam.project(p);
      const auto b = fast.project(p);
      ASSERT_EQ(a.has_value(), b.has_value()) << p.transpose();
      if (!a) continue;
      ++in_image;
      // Float arithmetic: within a thousandth of a pixel.
      const double dx = std::abs(a->x() - b->x());
      EXPECT_LT(std::min(dx, cam.width - dx), 1e-3);
      EXPECT_NEAR(a->y(), b->y(), 1e-3);
    }
    EXPECT_GT(in_image, 10000) << vertical;
  }
}

TEST(Fusion, CropsTheKeyframePictureAcrossTheSeam) {
  cv::Mat img(4, 10, CV_8UC3);
  for (int x = 0; x < 10; ++x) img.col(x).setTo(cv::Scalar(x, 0, 0));
  const cv::Mat crop = cropWrapped(img, cv::Rect(8, 1, 4, 2));
  ASSERT_EQ(crop.cols, 4);
  ASSERT_EQ(crop.rows, 2);
  EXPECT_EQ(crop.at<cv::Vec3b>(0, 0)[0], 8);
  EXPECT_EQ(crop.at<cv::Vec3b>(0, 1)[0], 9);
  EXPECT_EQ(crop.at<cv::Vec3b>(0, 2)[0], 0);
  EXPECT_EQ(crop.at<cv::Vec3b>(1, 3)[0], 1);
}

TEST(Fusion, ScanBufferPicksTheSweepNearestTheFrame) {
  ScanBuffer buffer(2);
  const auto sweep = [](TimeNs t0) {
    RegisteredScan s;
    s.t_begin_ns = t0;
    s.t_end_ns = t0 + 99 * kNsPerMs;
    s.W_points.emplace_back(1.0f, 0.0f, 0.0f);
    s.range_m.push_back(1.0f);
    return s;
  };
  buffer.push(sweep(0));
  buffer.push(sweep(100 * kNsPerMs));
  buffer.push(sweep(200 * kNsPerMs));  // the first one drops out
  EXPECT_EQ(buffer.size(), 2u);
  const DurationNs tol = 50 * kNsPerMs;
  EXPECT_EQ(buffer.match(150 * kNsPerMs, tol)->t_begin_ns, 100 * kNsPerMs);
  EXPECT_EQ(buffer.match(199 * kNsPerMs + kNsPerMs / 2, tol)->t_begin_ns, 200 * kNsPerMs);
  EXPECT_EQ(buffer.match(320 * kNsPerMs, tol)->t_begin_ns, 200 * kNsPerMs);
  EXPECT_EQ(buffer.match(350 * kNsPerMs, tol), nullptr);
  EXPECT_EQ(buffer.match(40 * kNsPerMs, tol), nullptr);  // its sweep is gone
}

TEST(Fusion, RegistersOnlyValidColumnsWithAPose) {
  Rig rig;
  const auto object = patch(Vec3(3.0, 0.0, 0.5), 2, 0.02);  // 25 points
  const auto still = [](TimeNs) { return Pose3::Identity(); };
  LidarScan raw = scanOf(object, spreadOverSweep(object.size()), still, rig.T_B_S);
  raw.column_valid[3] = 0;
  raw.S_points[4] = Vec3f::Zero();  // no return
  raw.range_m[4] = 0.0f;
  PoseHistory poses;  // poses only up to the middle of the sweep
  poses.push(kT0 - kSweep, Pose3::Identity());
  poses.push(kT0 + kSweep / 2, Pose3::Identity());
  const RegisteredScan scan = registerScan(raw, poses, rig.T_B_S, 0.3, 0);
  EXPECT_EQ(scan.columns_without_pose, 12);
  EXPECT_EQ(scan.size(), 25u - 12u - 2u);
  EXPECT_EQ(scan.t_begin_ns, kT0);
  EXPECT_LE(scan.t_end_ns, kT0 + kSweep / 2);
}

}  // namespace
}  // namespace vantage::mapping
