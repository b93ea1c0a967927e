// vantage-sim: the simulator's command line — render a panorama, draw a plan view, compute the
// ground truth of a scene, or run the simulated robot in real time for hardware-in-the-loop.
#include <CLI/CLI.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "tools/sim/dds_bridge.h"
#include "tools/sim/hil.h"
#include "tools/sim/render.h"
#include "tools/sim/scene.h"
#include "tools/sim/simulator.h"

using namespace vantage;
using namespace vantage::sim;

namespace {

std::atomic<bool> g_stop{false};

Pose2 parsePose(const std::string& s) {
  Pose2 p;
  char c1 = 0, c2 = 0;
  std::istringstream in(s);
  if (!(in >> p.x >> c1 >> p.y >> c2 >> p.yaw) || c1 != ',' || c2 != ',') {
    throw std::runtime_error("--pose: expected x,y,yaw (m, m, deg), got '" + s + "'");
  }
  p.yaw *= kPi / 180.0;
  return p;
}

std::string stem(const std::string& out) {
  const std::filesystem::path p(out);
  return (p.parent_path() / p.stem()).string();
}

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

struct Common {
  std::string scene = "office";
  std::string robot;                                     // "" = the scene's default
  double range_m = 0;                                    // 0 = the scene's default
  double sector_radius_m = 0, sector_min_radius_m = -1;  // observation spaces (0 / -1: default)
  std::uint64_t seed = 1;
};

void addCommon(CLI::App* app, Common& c) {
  app->add_option("--scene", c.scene, "scene name (config/scenes) or scene YAML")->required();
  app->add_option("--robot", c.robot, "robot profile name or YAML (default: the scene's)");
  app->add_option("--range", c.range_m, "effective mapping range, m (default: the scene's)");
  app->add_option("--seed", c.seed, "simulation seed");
  app->add_option("--sector-radius", c.sector_radius_m,
                  "observation space radius r, m (a mission's sectors.radius_m)");
  app->add_option("--sector-min-radius", c.sector_min_radius_m,
                  "closest usable distance, m (a mission's sectors.min_radius_m)");
}

SimConfig simConfig(const Common& c) {
  const LoadedScene scene = loadScene(c.scene);
  SimConfig cfg;
  cfg.scene = scene.file;
  cfg.robot = loadRobotProfile(c.robot.empty() ? scene.config.robot : c.robot);
  cfg.ground_truth.effective_range_m = c.range_m > 0 ? c.range_m : scene.config.effective_range_m;
  if (c.sector_radius_m > 0) cfg.ground_truth.sectors.radius_m = c.sector_radius_m;
  if (c.sector_min_radius_m >= 0) cfg.ground_truth.sectors.min_radius_m = c.sector_min_radius_m;
  const std::string bad = cfg.ground_truth.sectors.validate();
  if (!bad.empty()) throw std::runtime_error("sectors: " + bad);
  return cfg;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"vantage-sim: the vantage simulator"};
  app.require_subcommand(1);
  Common common;
  std::string out, pose_text, dest = "127.0.0.1";
  double px_per_m = 20.0, duration_s = 0;
  int width = 1920, height = 880, port = 7502;
  bool reachable = false;

  auto* render = app.add_subcommand("render", "render the panorama (RGB + instance image)");
  addCommon(render, common);
  render->add_option("--pose", pose_text, "x,y,yaw (m, m, deg); default: the scene's start");
  render->add_option("--out", out, "output PNG (also <out>_instances.png and <out>_detections.png)")
      ->required();
  render->add_option("--width", width, "panorama width, px");
  render->add_option("--height", height, "panorama height, px");

  auto* topdown = app.add_subcommand("topdown", "plan view with the targets labelled");
  addCommon(topdown, common);
  topdown->add_option("--out", out, "output PNG")->required();
  topdown->add_option("--px-per-m", px_per_m, "scale, px per m");
  topdown->add_flag("--reachable", reachable, "tint the floor the robot can reach (green)");

  auto* gt = app.add_subcommand("gt", "compute (or load from the cache) the ground truth");
  addCommon(gt, common);

  auto* hil = app.add_subcommand("hil", "real time: LiDAR packets over UDP, the base on a bridge");
  addCommon(hil, common);
  hil->add_option("--dest", dest, "LiDAR packet destination (IPv4)");
  hil->add_option("--port", port, "LiDAR UDP port");
  hil->add_option("--duration", duration_s, "seconds to run (0 = until Ctrl-C)");
  std::string bridge_kind = "dds", metadata_out;
  DdsBridgeOptions bridge_opt;
  hil->add_option(
         "--bridge", bridge_kind,
         "dds: odometry, camera, detections and cmd_vel over DDS (ROS 2 names); lidar: LiDAR only, "
         "the base holds still")
      ->check(CLI::IsMember({"dds", "lidar"}));
  hil->add_option("--domain", bridge_opt.dds.domain_id, "DDS domain (ROS_DOMAIN_ID)");
  hil->add_option("--dds-config", bridge_opt.dds.config_file,
                  "Cyclone DDS XML, e.g. config/dds/loopback.xml ('' = environment)");
  hil->add_flag("!--no-camera", bridge_opt.camera, "send no camera frames");
  hil->add_flag("!--no-detections", bridge_opt.detections, "send no detections");
  hil->add_option("--metadata-out", metadata_out,
                  "write the simulated sensor's metadata JSON here first (what vantage's "
                  "hardware.ouster_metadata names)");

  CLI11_PARSE(app, argc, argv);
  try {
    const SimConfig cfg = simConfig(common);
    const auto t0 = std::chrono::steady_clock::now();
    Simulator sim(cfg, common.seed);
    const World& world = sim.world();
    std::printf("scene %s: %zu triangles, %zu instances, %zu targets, built in %.0f ms\n",
                common.scene.c_str(), world.triangles().size(), world.instances().size(),
                world.targets().size(), msSince(t0));
    if (render->parsed()) {
      const Pose2 p = pose_text.empty() ? world.start() : parsePose(pose_text);
      PanoramaModel model;
      model.width = width;
      model.height = height;
      const auto t1 = std::chrono::steady_clock::now();
      const Panorama pano = renderPanorama(world, model, toPose3(p) * cfg.robot.camera.pose());
      std::printf("rendered %dx%d in %.0f ms\n", width, height, msSince(t1));
      const DetectionFrame det =
          detectInstances(world, pano.instances, cfg.camera.detector, 1, 0, 0);
      for (const Detection& d : det.detections) {
        const std::string who =
            d.track_id > 0 ? world.instance(d.track_id).name : "(false positive)";
        std::printf("  detection %-18s %-13s box %4d,%4d %4dx%-4d %6d px\n", who.c_str(),
                    d.label.c_str(), d.box.x, d.box.y, d.box.width, d.box.height, d.area());
      }
      if (!cv::imwrite(out, pano.bgr)) throw std::runtime_error("cannot write " + out);
      cv::imwrite(stem(out) + "_instances.png", colorizeInstances(pano.instances));
      // The detector's view: masks tinted, boxes (split at the seam when they wrap) and labels.
      cv::Mat overlay = pano.bgr.clone();
      for (const Detection& d : det.detections) {
        for (int y = 0; y < d.box.height; ++y) {
          for (int x = 0; x < d.box.width; ++x) {
            if (!d.mask.at<std::uint8_t>(y, x)) continue;
            cv::Vec3b& px = overlay.at<cv::Vec3b>(d.box.y + y, (d.box.x + x) % overlay.cols);
            px = cv::Vec3b(px[0] / 2, static_cast<uchar>(px[1] / 2 + 127), px[2] / 2);
          }
        }
        for (int shift : {0, -overlay.cols}) {
          const cv::Rect r(d.box.x + shift, d.box.y, d.box.width, d.box.height);
          cv::rectangle(overlay, r, cv::Scalar(0, 255, 0), 2);
          cv::putText(overlay, d.label, cv::Point(r.x, std::max(12, r.y - 4)),
                      cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 255, 0), 1, cv::LINE_AA);
        }
      }
      cv::imwrite(stem(out) + "_detections.png", overlay);
    } else if (topdown->parsed()) {
      TopdownOptions opt;
      opt.px_per_m = px_per_m;
      cv::Mat mask;
      if (reachable) {
        const ReachableFloor f = computeReachableFloor(world, sim.groundTruthSettings());
        mask =
            cv::Mat(f.rows, f.cols, CV_8U, const_cast<std::uint8_t*>(f.reachable.data())).clone();
        opt.reachable = &mask;
        opt.reachable_origin_x = f.origin_x;
        opt.reachable_origin_y = f.origin_y;
        opt.reachable_res_m = f.resolution_m;
      }
      if (!cv::imwrite(out, renderTopdown(world, opt)))
        throw std::runtime_error("cannot write " + out);
    } else if (gt->parsed()) {
      const auto t1 = std::chrono::steady_clock::now();
      const GroundTruth& g = sim.groundTruth();
      std::printf("ground truth (%s) in %.1f s: key %016llx\n",
                  g.from_cache ? "loaded from the cache" : "computed", msSince(t1) / 1000.0,
                  static_cast<unsigned long long>(g.key));
      std::printf("  reachable floor %.1f m^2, %zu sensor poses, range %.1f m\n",
                  g.reachableCells() * g.floor_resolution_m * g.floor_resolution_m, g.sensor_poses,
                  cfg.ground_truth.effective_range_m);
      std::printf("  observable voxels %zu (occupied %zu) at %.2f m\n", g.observable.size(),
                  g.observable_occupied.size(), g.resolution_m);
      std::printf("  background surface points %zu (keep fraction %.4f of %.0f mm spacing)\n",
                  g.background_points.size(), g.background_keep_fraction,
                  g.surface_spacing_m * 1000);
      int expected = 0;
      for (const auto& o : g.objects) {
        int e = 0;
        std::string sectors;
        for (auto x : o.sector_expected) {
          e += x;
          sectors += x ? '#' : '.';
        }
        expected += e;
        std::printf(
            "  %-18s %-13s sectors %s (%d)  %7zu surface points  box (%.2f, %.2f, %.2f)-"
            "(%.2f, %.2f, %.2f)\n",
            o.name.c_str(), o.label.c_str(), sectors.c_str(), e, o.points.size(), o.W_box.min.x(),
            o.W_box.min.y(), o.W_box.min.z(), o.W_box.max.x(), o.W_box.max.y(), o.W_box.max.z());
        // Where each expected sector is seen from (the first reachable place found).
        for (std::size_t m = 0; m < o.sector_witness.size(); ++m) {
          if (!o.sector_expected[m]) continue;
          std::printf(
              "    sector %zu from (%.2f, %.2f): %d of %d samples seen, %d px, %d returns\n", m,
              o.sector_witness[m].x(), o.sector_witness[m].y(), o.sector_witness_seen[m],
              o.sector_samples, o.sector_witness_pixels[m], o.sector_witness_returns[m]);
        }
      }
      std::printf("  %zu targets, %d expected sectors\n", g.objects.size(), expected);
    } else if (hil->parsed()) {
      std::signal(SIGINT, [](int) { g_stop = true; });
      std::signal(SIGTERM, [](int) { g_stop = true; });
      HilOptions opt;
      opt.dest_host = dest;
      opt.lidar_port = port;
      opt.duration_s = duration_s;
      if (!metadata_out.empty()) {
        // Written whole under a temporary name, then renamed: a reader never sees half of it.
        const std::string tmp = metadata_out + ".tmp";
        std::ofstream(tmp) << sim.lidarMetadataJson();
        std::filesystem::rename(tmp, metadata_out);
        std::printf("hil: sensor metadata in %s\n", metadata_out.c_str());
      }
      std::unique_ptr<HilBridge> bridge;
      if (bridge_kind == "dds") {
        bridge = std::make_unique<DdsBridge>(bridge_opt, sim.time());
      } else {
        bridge = std::make_unique<LidarOnlyBridge>();
      }
      std::printf("hil: OS-1-128 %dx%d packets to %s:%d, %s\n", cfg.lidar.columns,
                  cfg.lidar.rate_hz, dest.c_str(), port,
                  bridge_kind == "dds"
                      ? ("odometry, camera, detections and cmd_vel on DDS domain " +
                         std::to_string(bridge_opt.dds.domain_id))
                            .c_str()
                      : "the base holds still");
      std::fflush(stdout);
      const HilStats st = runHil(sim, opt, *bridge, g_stop);
      const auto* dds_bridge = dynamic_cast<const DdsBridge*>(bridge.get());
      std::printf(
          "hil: %.1f s, %llu packets sent, %llu send errors, %llu late ticks, %llu camera "
          "frames, %llu velocity commands received\n",
          st.sim_seconds, static_cast<unsigned long long>(st.packets_sent),
          static_cast<unsigned long long>(st.send_errors),
          static_cast<unsigned long long>(st.late_ticks),
          static_cast<unsigned long long>(st.camera_frames),
          static_cast<unsigned long long>(dds_bridge ? dds_bridge->commandsReceived() : 0));
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vantage-sim: %s\n", e.what());
    return 1;
  }
  return 0;
}
