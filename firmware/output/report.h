// report.html: one self-contained page (images embedded) with the mission's figures, the
// top-down map, and every object with its sector keyframes and a view of its dense cloud.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace vantage::out {

struct ReportObject {
  int id = -1;
  std::string label;
  std::string cloud_png;                 // file, relative to the output folder ("" = none)
  std::vector<std::string> sector_jpgs;  // one per sector, "" where the sector has no keyframe
  std::size_t points = 0;
  bool matched = false;  // matched to a ground-truth object (sim)
};

struct ReportData {
  nlohmann::json summary;   // summary.json
  std::string topdown_png;  // relative to the output folder
  std::vector<ReportObject> objects;
  std::vector<std::string> events;  // events.log lines (the page shows the last ones)
};

// Builds the page; images are read from `out_dir` and embedded as data: URIs.
std::string renderReportHtml(const ReportData& data, const std::string& out_dir);

std::string base64(const std::string& bytes);
std::string htmlEscape(const std::string& s);

}  // namespace vantage::out
