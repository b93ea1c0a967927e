// vantage-sim: the simulator's command line — render a panorama, draw a plan view, compute the
// ground truth of a scene, or run the simulated robot in real time for hardware-in-the-loop.
#include <CLI/CLI.hpp>
#include <opencv2/imgcodecs.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "tools/sim/render.h"
#include "tools/sim/scene.h"

using namespace vantage;
using namespace vantage::sim;

namespace {

Pose2 parsePose(const std::string& s) {
  Pose2 p;
  char c1 = 0, c2 = 0;
  std::istringstream in(s);
  if (!(in >> p.x >> c1 >> p.y >> c2 >> p.yaw) || c1 != ',' || c2 != ',') {
    throw CLI::ValidationError("--pose", "expected x,y,yaw (m, m, deg), got '" + s + "'");
  }
  p.yaw *= kPi / 180.0;
  return p;
}

std::string stem(const std::string& out) {
  const std::filesystem::path p(out);
  return (p.parent_path() / p.stem()).string();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"vantage-sim: the vantage simulator"};
  app.require_subcommand(1);
  std::string scene_name = "office", out, pose_text;
  double px_per_m = 20.0;
  int width = 1920, height = 880;
  double cam_z = 1.0;

  auto* render = app.add_subcommand("render", "render the panorama (RGB + instance image)");
  render->add_option("--scene", scene_name, "scene name or YAML file")->required();
  render->add_option("--pose", pose_text, "x,y,yaw (m, m, deg); default: the scene's start");
  render->add_option("--out", out, "output PNG")->required();
  render->add_option("--width", width, "panorama width (px)");
  render->add_option("--height", height, "panorama height (px)");
  render->add_option("--camera-z", cam_z, "camera height above the floor (m)");

  auto* topdown = app.add_subcommand("topdown", "plan view with the targets labelled");
  topdown->add_option("--scene", scene_name, "scene name or YAML file")->required();
  topdown->add_option("--out", out, "output PNG")->required();
  topdown->add_option("--px-per-m", px_per_m, "scale");

  CLI11_PARSE(app, argc, argv);
  try {
    const LoadedScene scene = loadScene(scene_name);
    const auto t0 = std::chrono::steady_clock::now();
    const World world = buildWorld(scene);
    const double build_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    std::printf("scene %s: %zu triangles, %zu instances, %zu targets, built in %.0f ms\n",
                scene.config.name.c_str(), world.triangles().size(), world.instances().size(),
                world.targets().size(), build_ms);
    if (render->parsed()) {
      const Pose2 p = pose_text.empty() ? world.start() : parsePose(pose_text);
      PanoramaModel model;
      model.width = width;
      model.height = height;
      const auto t1 = std::chrono::steady_clock::now();
      const Panorama pano = renderPanorama(world, model, toPose3(p, cam_z));
      std::printf("rendered %dx%d in %.0f ms\n", width, height,
                  std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t1).count());
      cv::imwrite(out, pano.bgr);
      cv::imwrite(stem(out) + "_instances.png", colorizeInstances(pano.instances));
    } else if (topdown->parsed()) {
      TopdownOptions opt;
      opt.px_per_m = px_per_m;
      cv::imwrite(out, renderTopdown(world, opt));
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vantage-sim: %s\n", e.what());
    return 1;
  }
  return 0;
}
