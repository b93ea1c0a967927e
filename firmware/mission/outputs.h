// The outputs of a mission (DESIGN.md "Outputs"): summary.json with the figures, trajectory,
// events, occupancy.bt, dense clouds as PLY, sector keyframes, top-down map and report.html —
// each written atomically. Also used for checkpoints during the run.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/metrics/dense_map_metrics.h"
#include "core/metrics/object_metrics.h"
#include "core/planning/plan.h"
#include "firmware/mission/events.h"
#include "firmware/mission/mission_state.h"
#include "firmware/mission/pipeline.h"
#include "firmware/settings.h"
#include "scheduler/perf.h"
#include "tools/sim/ground_truth.h"

namespace vantage {

struct OutputInputs {
  const VantageConfig* cfg = nullptr;
  std::string out_dir;
  std::string effective_yaml;
  std::string status;
  std::string failure;
  TimeNs end = 0;
  TimeNs complete_time = -1;
  double wall_s = 0;
  const MappingPipeline* pipeline = nullptr;
  const sim::GroundTruth* gt = nullptr;  // null off the simulator
  VpStatus vp;
  const EventLog* events = nullptr;
  const std::vector<TrajectoryRow>* trajectory = nullptr;
  double path_length_m = 0;
  std::vector<sched::TaskPerf> perf;
  std::size_t recoveries = 0;
  std::size_t collisions = 0;
  planning::Plan last_plan;
  // True once a stop was asked for while the outputs are being written (systemctl stop after
  // the mission ended): the maps and the summary are still written, what only evaluates or
  // illustrates them — the ground-truth figures, the objects' cloud renders — is skipped, so
  // that the process is done within the stop timeout. Null = never.
  std::function<bool()> interrupted;
};

// Writes everything and returns summary.json's content.
nlohmann::json writeOutputs(const OutputInputs& in);

// trajectory.csv text (fixed formatting: its SHA-256 is the run's fingerprint).
std::string trajectoryCsv(const std::vector<TrajectoryRow>& rows);

std::string describeCollision(const sim::CollisionEvent& e);

// The simulator's ground-truth objects as the metrics take them (box, label, expected sectors),
// and its surface samples for the dense-map figures.
std::vector<metrics::GtObject> gtObjects(const sim::GroundTruth& gt);
metrics::GtSurfaces gtSurfaces(const sim::GroundTruth& gt);

// summary.json's "vp_sectors": per ground-truth object its expected and observed sectors (the
// mission's own record, as vp_observed counts them) and, for each expected sector left
// unobserved, how near the driven path came to it (metrics::sectorApproaches): entries and time
// inside (a robot that stood there without a valid detection), else the closest distance, when
// and where (a sector the robot never got into).
nlohmann::json vpSectors(const sim::GroundTruth& gt, const VpStatus& vp,
                         const std::vector<TrajectoryRow>& trajectory, const SectorConfig& sectors);

}  // namespace vantage
