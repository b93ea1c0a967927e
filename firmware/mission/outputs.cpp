#include "firmware/mission/outputs.h"

#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "core/mapping/ply.h"
#include "core/mapping/semantic_cloud.h"
#include "core/metrics/cloud_metrics.h"
#include "core/metrics/map_completeness.h"
#include "core/metrics/object_metrics.h"
#include "core/metrics/sector_approach.h"
#include "firmware/output/atomic_file.h"
#include "firmware/output/cloud_render.h"
#include "firmware/output/report.h"
#include "firmware/output/sha256.h"

namespace vantage {
namespace fs = std::filesystem;

namespace {

std::string safeName(const std::string& s) {
  std::string o;
  for (char c : s) o += (std::isalnum(static_cast<unsigned char>(c)) || c == '_') ? c : '_';
  return o;
}

cv::Scalar labelColour(const std::string& label) {
  static const std::map<std::string, cv::Scalar> k = {
      {"chair", {40, 90, 230}},         {"forklift", {0, 170, 255}},
      {"robot_arm", {200, 60, 160}},    {"window_frame", {230, 150, 40}},
      {"work_platform", {60, 160, 60}}, {"traffic_cone", {0, 100, 255}}};
  auto it = k.find(label);
  if (it != k.end()) return it->second;
  const std::size_t h = std::hash<std::string>{}(label);
  return cv::Scalar(60 + h % 160, 60 + (h / 160) % 160, 60 + (h / 25600) % 160);
}

void writeImage(const std::string& path, const cv::Mat& img, const std::string& ext) {
  std::vector<std::uint8_t> buf;
  std::vector<int> params;
  if (ext == ".jpg") params = {cv::IMWRITE_JPEG_QUALITY, 90};
  if (!cv::imencode(ext, img, buf, params)) throw std::runtime_error("cannot encode " + path);
  out::writeFileAtomic(path,
                       std::string_view(reinterpret_cast<const char*>(buf.data()), buf.size()));
}

// Plan view: free / occupied / unknown columns in the body's height band, the driven path
// coloured by time, the objects with their ids, the last plan's viewpoints.
cv::Mat renderTopdown(const OutputInputs& in, const mapping::LabelledCloud* cloud) {
  const auto& map = in.pipeline->occupancy();
  const double res = map.resolution();
  Aabb3 b = map.knownBounds();
  if (in.gt) {
    // Cover the whole reachable floor as well.
    b.extend(Vec3(in.gt->floor_origin_x, in.gt->floor_origin_y, 0));
    b.extend(Vec3(in.gt->floor_origin_x + in.gt->floor_cols * in.gt->floor_resolution_m,
                  in.gt->floor_origin_y + in.gt->floor_rows * in.gt->floor_resolution_m, 0));
  }
  if (b.empty()) b = Aabb3::fromMinMax(Vec3(-5, -5, 0), Vec3(5, 5, 1));
  const double margin = 1.0;
  // At least 900 px across the long side (a small site would be a thumbnail), at most 60 px/m.
  const double extent = std::max(b.max.x() - b.min.x(), b.max.y() - b.min.y()) + 2 * margin;
  const double ppm =
      std::max(in.cfg->output.topdown_px_per_m, std::min(60.0, 900.0 / std::max(1.0, extent)));
  const double x0 = b.min.x() - margin, y0 = b.min.y() - margin;
  const int W = std::max(64, static_cast<int>((b.max.x() - b.min.x() + 2 * margin) * ppm));
  const int H = std::max(64, static_cast<int>((b.max.y() - b.min.y() + 2 * margin) * ppm));
  const int gw = static_cast<int>(std::ceil((W / ppm) / res)) + 1;
  const int gh = static_cast<int>(std::ceil((H / ppm) / res)) + 1;
  std::vector<std::uint8_t> col(static_cast<std::size_t>(gw) * gh, 0);  // 0 unknown 1 free 2 occ
  const double z_lo = 0.1, z_hi = in.cfg->robot.height_m;
  map.forEachKnown([&](const mapping::CellKey& k, mapping::Occupancy s) {
    const Vec3 c = map.centerOf(k);
    if (c.z() < z_lo || c.z() > z_hi) return;
    const int gx = static_cast<int>((c.x() - x0) / res), gy = static_cast<int>((c.y() - y0) / res);
    if (gx < 0 || gy < 0 || gx >= gw || gy >= gh) return;
    std::uint8_t& v = col[static_cast<std::size_t>(gy) * gw + gx];
    v = std::max<std::uint8_t>(v, s == mapping::Occupancy::Occupied ? 2 : 1);
  });
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(205, 205, 205));
  auto px = [&](double x, double y) {
    return cv::Point(static_cast<int>((x - x0) * ppm), H - 1 - static_cast<int>((y - y0) * ppm));
  };
  for (int gy = 0; gy < gh; ++gy) {
    for (int gx = 0; gx < gw; ++gx) {
      const std::uint8_t v = col[static_cast<std::size_t>(gy) * gw + gx];
      if (v == 0) continue;
      const cv::Point p0 = px(x0 + gx * res, y0 + (gy + 1) * res);
      const cv::Point p1 = px(x0 + (gx + 1) * res, y0 + gy * res);
      cv::rectangle(img, p0, p1, v == 2 ? cv::Scalar(55, 55, 55) : cv::Scalar(255, 255, 255),
                    cv::FILLED);
    }
  }
  // Obstacles below the map's body band (low-obstacle layer) that the map does not show, orange.
  const auto low = in.pipeline->lowObstacles().snapshot();
  for (const std::int64_t k : low->packed()) {
    const mapping::ColumnKey c = mapping::ColumnKey::unpack(k);
    const double cx = c.x * res, cy = c.y * res;
    const int gx = static_cast<int>((cx + 0.5 * res - x0) / res),
              gy = static_cast<int>((cy + 0.5 * res - y0) / res);
    if (gx >= 0 && gy >= 0 && gx < gw && gy < gh &&
        col[static_cast<std::size_t>(gy) * gw + gx] == 2)
      continue;
    cv::rectangle(img, px(cx, cy + res), px(cx + res, cy), cv::Scalar(0, 140, 255), cv::FILLED);
  }
  // Object points over the map, then boxes and ids.
  if (cloud) {
    for (std::size_t i = 0; i < cloud->size(); ++i) {
      if (cloud->instance[i] == mapping::kBackgroundInstance) continue;
      const cv::Scalar c = labelColour(cloud->labels[cloud->label[i]]);
      const cv::Point p = px(cloud->points[i].x(), cloud->points[i].y());
      if (p.x >= 0 && p.y >= 0 && p.x < W && p.y < H) {
        img.at<cv::Vec3b>(p) = cv::Vec3b(c[0], c[1], c[2]);
      }
    }
  }
  for (const auto& o : in.pipeline->objects().summaries()) {
    if (!o.confirmed) continue;
    const cv::Scalar c = labelColour(o.label);
    cv::rectangle(img, px(o.W_box.min.x(), o.W_box.max.y()), px(o.W_box.max.x(), o.W_box.min.y()),
                  c, 2);
    cv::putText(img, "#" + std::to_string(o.id) + " " + o.label,
                px(o.W_box.min.x(), o.W_box.max.y()) + cv::Point(0, -4), cv::FONT_HERSHEY_SIMPLEX,
                0.4, c, 1, cv::LINE_AA);
  }
  // Viewpoints of the last plan.
  for (const auto& v : in.last_plan.viewpoints) {
    const bool sem = v.kind == planning::ViewpointKind::Semantic;
    cv::circle(img, px(v.p.x(), v.p.y()), sem ? 4 : 3,
               sem ? cv::Scalar(200, 0, 200) : cv::Scalar(200, 160, 0), 1, cv::LINE_AA);
  }
  // Driven path, blue (start) to red (end).
  const auto& tr = *in.trajectory;
  for (std::size_t i = 1; i < tr.size(); ++i) {
    const double t = tr.size() > 1 ? double(i) / double(tr.size() - 1) : 0.0;
    const cv::Vec3b c = out::colormap(t);
    cv::line(img, px(tr[i - 1].x, tr[i - 1].y), px(tr[i].x, tr[i].y), cv::Scalar(c[0], c[1], c[2]),
             2, cv::LINE_AA);
  }
  if (!tr.empty()) {
    cv::circle(img, px(tr.front().x, tr.front().y), 6, cv::Scalar(0, 160, 0), 2, cv::LINE_AA);
    cv::drawMarker(img, px(tr.back().x, tr.back().y), cv::Scalar(0, 0, 200), cv::MARKER_CROSS, 12,
                   2);
  }
  // Scale bar: 5 m.
  const cv::Point s0(12, H - 14);
  cv::line(img, s0, s0 + cv::Point(static_cast<int>(5 * ppm), 0), cv::Scalar(0, 0, 0), 2);
  cv::putText(img, "5 m", s0 + cv::Point(0, -6), cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  return img;
}

}  // namespace

std::vector<metrics::GtObject> gtObjects(const sim::GroundTruth& gt) {
  std::vector<metrics::GtObject> out;
  for (const auto& o : gt.objects) {
    metrics::GtObject g;
    g.id = o.instance;
    g.label = o.label;
    g.W_box = o.W_box;
    for (int m = 0; m < static_cast<int>(o.sector_expected.size()); ++m) {
      if (o.sector_expected[m]) g.expected_sectors.push_back(m);
    }
    out.push_back(std::move(g));
  }
  return out;
}

nlohmann::json vpSectors(const sim::GroundTruth& gt, const VpStatus& vp,
                         const std::vector<TrajectoryRow>& trajectory,
                         const SectorConfig& sectors) {
  std::vector<metrics::PathSample> path;
  path.reserve(trajectory.size());
  for (const auto& r : trajectory) path.push_back({toSec(r.t), Vec2(r.x, r.y)});
  // Rounded to 1 / per decimals (printed short: 47.3, not 47.300000000000004).
  auto round = [](double v, double per) {
    return std::isfinite(v) ? std::round(v * per) / per : v;
  };
  nlohmann::json out = nlohmann::json::array();
  for (const auto& o : gt.objects) {
    nlohmann::json expected = nlohmann::json::array(), observed = nlohmann::json::array(),
                   missed = nlohmann::json::array();
    std::vector<int> todo;
    for (int m = 0; m < static_cast<int>(o.sector_expected.size()); ++m) {
      if (!o.sector_expected[m]) continue;
      expected.push_back(m);
      if (vp.observed.count({o.instance, m})) {
        observed.push_back(m);
      } else {
        todo.push_back(m);
      }
    }
    if (!todo.empty()) {
      const auto approach = metrics::sectorApproaches(o.W_box, sectors, path);
      for (int m : todo) {
        const metrics::SectorApproach& a = approach[static_cast<std::size_t>(m)];
        nlohmann::json j = {
            {"sector", m}, {"entries", a.entries}, {"time_inside_s", round(a.time_inside_s, 10)}};
        if (std::isfinite(a.closest_m)) {
          j["closest_m"] = round(a.closest_m, 100);
          j["closest_t_s"] = round(a.closest_t_s, 10);
          j["closest_at"] = {round(a.closest_at.x(), 100), round(a.closest_at.y(), 100)};
        } else {
          j["closest_m"] = nullptr;
        }
        // Why the ground truth expects it: the place found to see it, and how near the robot came.
        if (m < static_cast<int>(o.sector_witness.size()) && o.sector_witness[m].allFinite()) {
          const Vec2 w = o.sector_witness[m];
          nlohmann::json wj = {{"at", {round(w.x(), 1000), round(w.y(), 1000)}},
                               {"sees", o.sector_witness_seen[m]},
                               {"of", o.sector_samples}};
          // What a detection there gets: the camera's pixels of it, fusion's LiDAR returns.
          if (m < static_cast<int>(o.sector_witness_pixels.size()))
            wj["pixels"] = o.sector_witness_pixels[m];
          if (m < static_cast<int>(o.sector_witness_returns.size()))
            wj["returns"] = o.sector_witness_returns[m];
          const metrics::PointApproach near = metrics::closestApproach(w, path);
          if (std::isfinite(near.distance_m)) {
            wj["closest_m"] = round(near.distance_m, 100);
            wj["closest_t_s"] = round(near.t_s, 10);
          }
          j["witness"] = std::move(wj);
        }
        missed.push_back(std::move(j));
      }
    }
    out.push_back({{"name", o.name},
                   {"label", o.label},
                   {"instance", o.instance},
                   {"expected", std::move(expected)},
                   {"observed", std::move(observed)},
                   {"missed", std::move(missed)}});
  }
  return out;
}

metrics::GtSurfaces gtSurfaces(const sim::GroundTruth& gt) {
  metrics::GtSurfaces s;
  for (const auto& o : gt.objects) {
    s.objects.points.insert(s.objects.points.end(), o.points.begin(), o.points.end());
    s.objects.normals.insert(s.objects.normals.end(), o.normals.begin(), o.normals.end());
  }
  s.objects.spacing_m = gt.surface_spacing_m;
  s.background.points = gt.background_points;
  s.background.normals = gt.background_normals;
  s.background.spacing_m = gt.surface_spacing_m;
  return s;
}

std::string describeCollision(const sim::CollisionEvent& e) {
  char b[200];
  std::snprintf(b, sizeof b, "body touched %s at (%.2f, %.2f, %.2f), base at (%.2f, %.2f)",
                e.label.empty() ? "the world" : e.label.c_str(), e.W_point.x(), e.W_point.y(),
                e.W_point.z(), e.pose.x, e.pose.y);
  return b;
}

std::string trajectoryCsv(const std::vector<TrajectoryRow>& rows) {
  std::string s = "t,x,y,z,yaw,v,state\n";
  char b[160];
  for (const auto& r : rows) {
    std::snprintf(b, sizeof b, "%.3f,%.4f,%.4f,%.4f,%.4f,%.3f,%s\n", toSec(r.t), r.x, r.y, r.z,
                  r.yaw, r.v, r.state.c_str());
    s += b;
  }
  return s;
}

nlohmann::json writeOutputs(const OutputInputs& in) {
  const VantageConfig& cfg = *in.cfg;
  const fs::path dir(in.out_dir);
  // The objects are written into objects.partial/ and swapped in whole at the end: the folder
  // then holds this run's objects only (a previous run into the same --out leaves none behind)
  // and never a half-written set. Leftovers of an interrupted swap go first.
  const fs::path objects_dir = dir / "objects", partial_dir = dir / "objects.partial",
                 old_dir = dir / "objects.old";
  fs::remove_all(partial_dir);
  fs::remove_all(old_dir);
  fs::create_directories(partial_dir);
  const MappingPipeline& pl = *in.pipeline;
  const auto& occ = pl.occupancy();
  std::string interrupted;  // what was skipped, once a stop arrived
  const auto stopAsked = [&](const char* skipping) {
    if (!interrupted.empty()) return true;
    if (!in.interrupted || !in.interrupted()) return false;
    interrupted = std::string("a stop signal arrived while the outputs were written: ") + skipping;
    spdlog::warn("{}", interrupted);
    return true;
  };

  // Logs and trajectory.
  const std::string csv = trajectoryCsv(*in.trajectory);
  out::writeFileAtomic((dir / "trajectory.csv").string(), std::string_view(csv));
  out::writeFileAtomic((dir / "events.log").string(), std::string_view(in.events->text()));
  if (!in.effective_yaml.empty()) {
    out::writeFileAtomic((dir / "config.yaml").string(), std::string_view(in.effective_yaml));
  }
  out::writeFileAtomic((dir / "occupancy.bt").string(),
                       [&](std::ostream& o) { occ.writeBinaryOctomap(o); });

  // Dense clouds: background and one per confirmed object.
  const mapping::LabelledCloud scene = mapping::extractSceneCloud(pl.dense(), pl.objects());
  const mapping::LabelledCloud background = scene.subset(mapping::kBackgroundInstance);
  out::writeFileAtomic((dir / "background.ply").string(),
                       [&](std::ostream& o) { mapping::writePly(o, background); });

  std::vector<out::ReportObject> report_objects;
  const auto summaries = pl.objects().summaries();
  const int M = cfg.sectors.count;
  for (const auto& model : pl.objects().models()) {
    if (!model.confirmed()) continue;
    const std::string name = std::to_string(model.id()) + "_" + safeName(model.label());
    const mapping::LabelledCloud cloud = scene.subset(model.id());
    out::writeFileAtomic((partial_dir / (name + ".ply")).string(),
                         [&](std::ostream& o) { mapping::writePly(o, cloud); });
    out::ReportObject ro;
    ro.id = model.id();
    ro.label = model.label();
    ro.points = cloud.size();
    fs::create_directories(partial_dir / name);
    for (int m = 0; m < M; ++m) {
      const mapping::Keyframe* kf = model.keyframeKept(m) ? model.keyframe(m) : nullptr;
      std::string rel;
      if (kf && !kf->image.empty()) {
        const std::string file = name + "/sector_" + std::to_string(m) + ".jpg";
        rel = "objects/" + file;
        writeImage((partial_dir / file).string(), kf->image, ".jpg");
      }
      ro.sector_jpgs.push_back(rel);
    }
    if (cfg.output.report && !stopAsked("the objects' cloud renders and the evaluation skipped")) {
      ro.cloud_png = "objects/" + name + ".png";
      writeImage((partial_dir / (name + ".png")).string(), out::renderCloud(cloud.points), ".png");
    }
    report_objects.push_back(std::move(ro));
  }
  if (fs::exists(objects_dir)) fs::rename(objects_dir, old_dir);
  fs::rename(partial_dir, objects_dir);
  fs::remove_all(old_dir);

  // Figures.
  nlohmann::json s;
  s["scene"] = cfg.sim.scene;
  s["mission"] = cfg.mission.name;
  s["planner"] = cfg.planning.planner + (cfg.planning.aggressive ? "" : "-noagc");
  s["robot"] = cfg.robot.name;
  s["seed"] = cfg.seed;
  s["status"] = in.status;
  s["failure"] = in.failure.empty() ? nlohmann::json(nullptr) : nlohmann::json(in.failure);
  s["runtime_s"] = toSec(in.complete_time >= 0 ? in.complete_time : in.end);
  s["sim_time_s"] = toSec(in.end);
  s["path_length_m"] = in.path_length_m;
  s["collisions"] = in.collisions;
  s["recoveries"] = in.recoveries;
  s["vp_expected"] = in.vp.expected;
  s["vp_observed"] = in.vp.observedExpected();
  s["vp_completeness"] =
      in.vp.expected > 0 ? double(in.vp.observedExpected()) / in.vp.expected : 1.0;
  s["map_completeness"] = nullptr;
  s["objects"] = {{"gt", 0}, {"mapped", 0}, {"false_positive", 0}};
  if (in.gt && !stopAsked("the evaluation against the ground truth skipped")) {
    std::vector<mapping::CellKey> keys;
    keys.reserve(in.gt->observable.size());
    in.gt->observable.forEach([&](const Vec3i& k) { keys.push_back(k); });
    s["map_completeness"] = metrics::mapCompleteness(occ, keys).ratio();

    const std::vector<metrics::GtObject> gto = gtObjects(*in.gt);
    const metrics::ObjectMatching match = metrics::matchObjects(gto, summaries);
    s["objects"] = {{"gt", match.gt},
                    {"mapped", match.mapped},
                    {"matched", match.matched},
                    {"false_positive", match.false_positive},
                    {"fragments", match.fragments}};
    // Each counted model as the planner saw it at the end: its box (whole voxels) and the
    // sectors it counts observed, with where each one's best view was taken from. Beside the
    // ground truth's `vp_sectors` it tells a sector the model counted and the ground truth did
    // not (a box a voxel off) from one nobody saw.
    nlohmann::json models = nlohmann::json::array();
    for (std::size_t i = 0; i < summaries.size(); ++i) {
      const mapping::ObjectSummary& o = summaries[i];
      if (!o.confirmed || o.W_box.empty()) continue;
      auto r2 = [](double v) { return std::round(v * 100.0) / 100.0; };
      nlohmann::json observed = nlohmann::json::object();
      for (std::size_t m = 0; m < o.sectors.size(); ++m) {
        if (!o.sectors[m].observed) continue;
        observed[std::to_string(m)] = {r2(o.sectors[m].W_from.x()), r2(o.sectors[m].W_from.y())};
      }
      const int g = match.mapped_to_gt[i];
      models.push_back(
          {{"id", o.id},
           {"label", o.label},
           {"gt", g >= 0 ? nlohmann::json(in.gt->objects[static_cast<std::size_t>(g)].name)
                         : nlohmann::json(nullptr)},
           {"box",
            {r2(o.W_box.min.x()), r2(o.W_box.min.y()), r2(o.W_box.min.z()), r2(o.W_box.max.x()),
             r2(o.W_box.max.y()), r2(o.W_box.max.z())}},
           {"observed_from", std::move(observed)}});
    }
    s["models"] = std::move(models);
    for (auto& ro : report_objects) {
      for (std::size_t i = 0; i < summaries.size(); ++i) {
        if (summaries[i].id == ro.id) ro.matched = match.mapped_to_gt[i] >= 0;
      }
    }
    const metrics::VpCompleteness vpm = metrics::vpCompleteness(gto, summaries, match, cfg.sectors);
    s["vp_completeness_mapping"] = vpm.ratio();
    s["vp_sectors"] = vpSectors(*in.gt, in.vp, *in.trajectory, cfg.sectors);
    const metrics::DenseMapAccuracy dm =
        metrics::denseMapAccuracy(gtSurfaces(*in.gt), scene, summaries, match);
    auto figures = [](const metrics::CloudAccuracy& a) {
      return nlohmann::json{{"completeness_2p5cm", a.completeness},
                            {"mean_error_m", a.mean_error_m},
                            {"gt_points", a.gt_points},
                            {"points", a.reconstructed_points}};
    };
    // The object map is the clouds of the models that are ground-truth objects (as the paper
    // evaluates its reconstructed objects); false positives are counted above and their clouds
    // measured apart, with every model's cloud together as a second figure.
    if (dm.objects.gt_points > 0) {
      s["object_map"] = figures(dm.objects);
      s["object_map"]["false_positive_points"] = dm.false_positive_points;
      s["object_map_all_models"] = figures(dm.objects_all_models);
    }
    if (dm.background.gt_points > 0) s["background_map"] = figures(dm.background);
  }
  const auto& low = pl.lowObstacles();
  s["low_obstacles"] = {{"enabled", low.enabled()},
                        {"min_height_m", low.minHeight()},
                        {"max_height_m", low.maxHeight()},
                        {"blocked_columns", low.snapshot()->size()}};
  const auto& dense = pl.dense();
  s["memory"] = {
      {"dense_bytes_per_occupied_voxel",
       dense.numVoxels() ? double(dense.memoryBytes()) / double(dense.numVoxels()) : 0.0},
      {"dense_points", dense.numStored()},
      {"dense_voxels", dense.numVoxels()},
      {"dense_bytes", dense.memoryBytes()},
      {"occupied_voxels", occ.numOccupied()},
      {"free_voxels", occ.numFree()}};
  nlohmann::json tasks = nlohmann::json::object();
  for (const auto& p : in.perf) {
    tasks[p.name] = {{"runs", p.runs},
                     {"overruns", p.overruns},
                     {"slips", p.slips},
                     {"p50_ms", p.exec.quantile(0.5) * 1e-6},
                     {"p99_ms", p.exec.quantile(0.99) * 1e-6},
                     {"max_ms", p.exec.max() * 1e-6},
                     {"budget_ms", p.budget_ns * 1e-6}};
  }
  s["tasks"] = tasks;
  const auto& c = pl.counters();
  s["mapping"] = {{"scans", c.scans},
                  {"incomplete_scans", c.incomplete_scans},
                  {"frames", c.frames},
                  {"frames_fused", c.frames_fused},
                  {"measurements", c.measurements},
                  {"models_rejected", c.models_rejected},
                  {"helper_cpu_s", c.helper_cpu_s}};
  s["wall_s"] = in.wall_s;
  s["realtime_factor"] = in.wall_s > 0 ? toSec(in.end) / in.wall_s : 0.0;
  s["trajectory_sha256"] = out::sha256Hex(csv);
  if (!interrupted.empty()) s["output_interrupted"] = interrupted;
  out::writeFileAtomic((dir / "summary.json").string(), std::string_view(s.dump(2) + "\n"));

  // Top-down map and the report.
  writeImage((dir / "topdown.png").string(), renderTopdown(in, &scene), ".png");
  if (cfg.output.report) {
    out::ReportData r;
    r.summary = s;
    r.topdown_png = "topdown.png";
    r.objects = std::move(report_objects);
    r.events = in.events->lines();
    out::writeFileAtomic((dir / "report.html").string(),
                         std::string_view(out::renderReportHtml(r, dir.string())));
  }
  return s;
}

}  // namespace vantage
