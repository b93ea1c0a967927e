#include "firmware/output/report.h"

#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include "firmware/output/atomic_file.h"

namespace vantage::out {

std::string base64(const std::string& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(in[i]) << 16) |
                       (static_cast<unsigned char>(in[i + 1]) << 8) |
                       static_cast<unsigned char>(in[i + 2]);
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += k[(v >> 6) & 63];
    out += k[v & 63];
  }
  if (i < in.size()) {
    unsigned v = static_cast<unsigned char>(in[i]) << 16;
    if (i + 1 < in.size()) v |= static_cast<unsigned char>(in[i + 1]) << 8;
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += i + 1 < in.size() ? k[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string htmlEscape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '&':
        o += "&amp;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

namespace {

std::string img(const std::string& out_dir, const std::string& rel, const std::string& alt,
                const std::string& cls) {
  if (rel.empty()) return "<div class=\"" + cls + " missing\">no view</div>";
  const std::string path = (std::filesystem::path(out_dir) / rel).string();
  if (!std::filesystem::exists(path)) return "<div class=\"" + cls + " missing\">missing</div>";
  const std::string mime = rel.size() > 4 && rel.substr(rel.size() - 4) == ".png" ? "png" : "jpeg";
  return "<img class=\"" + cls + "\" alt=\"" + htmlEscape(alt) + "\" src=\"data:image/" + mime +
         ";base64," + base64(readFile(path)) + "\">";
}

std::string num(const nlohmann::json& j, const char* key, int digits, double scale = 1.0,
                const char* suffix = "") {
  if (!j.contains(key) || !j[key].is_number()) return "–";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f%s", digits, j[key].get<double>() * scale, suffix);
  return b;
}

}  // namespace

std::string renderReportHtml(const ReportData& d, const std::string& out_dir) {
  const nlohmann::json& s = d.summary;
  std::ostringstream h;
  const std::string scene = s.value("scene", std::string("?"));
  const std::string status = s.value("status", std::string("?"));
  h << "<!doctype html><html><head><meta charset=\"utf-8\"><title>vantage — " << htmlEscape(scene)
    << "</title><style>"
    << "body{font-family:system-ui,sans-serif;margin:24px;color:#222;background:#fafafa}"
    << "h1{margin:0 0 4px}h2{margin:28px 0 8px;border-bottom:1px solid #ccc}"
    << ".status{display:inline-block;padding:2px 10px;border-radius:10px;color:#fff}"
    << ".complete{background:#2a8a3a}.failed{background:#b22}.aborted{background:#a70}"
    << "table{border-collapse:collapse}td,th{padding:3px 10px;border-bottom:1px solid #ddd;"
    << "text-align:left}td.n{text-align:right;font-variant-numeric:tabular-nums}"
    << ".topdown{max-width:100%;border:1px solid #ccc;background:#fff}"
    << ".obj{display:inline-block;vertical-align:top;margin:8px;padding:8px;background:#fff;"
    << "border:1px solid #ddd;border-radius:6px;width:500px}"
    << ".cloud{width:480px;height:360px;border:1px solid #eee}"
    << ".sectors{display:grid;grid-template-columns:repeat(4,1fr);gap:4px;margin-top:6px}"
    << ".sector{width:118px;height:90px;object-fit:contain;background:#eee;border:1px solid #ddd}"
    << ".missing{display:flex;align-items:center;justify-content:center;color:#999;"
    << "font-size:12px}.wrap{display:flex;gap:24px;flex-wrap:wrap}"
    << "pre{background:#fff;border:1px solid #ddd;padding:8px;max-height:300px;overflow:auto}"
    << "</style></head><body>";
  h << "<h1>vantage mission: " << htmlEscape(scene) << "</h1><p><span class=\"status "
    << htmlEscape(status) << "\">" << htmlEscape(status) << "</span> planner "
    << htmlEscape(s.value("planner", std::string("?"))) << ", seed " << s.value("seed", 0);
  if (s.contains("failure") && s["failure"].is_string()) {
    h << " — failure: " << htmlEscape(s["failure"].get<std::string>());
  }
  h << "</p>";

  h << "<div class=\"wrap\"><div><h2>Figures</h2><table>";
  auto row = [&](const std::string& name, const std::string& v) {
    h << "<tr><th>" << htmlEscape(name) << "</th><td class=\"n\">" << htmlEscape(v) << "</td></tr>";
  };
  row("Runtime", num(s, "runtime_s", 1, 1, " s"));
  row("Path length", num(s, "path_length_m", 1, 1, " m"));
  row("Map completeness", num(s, "map_completeness", 1, 100, " %"));
  row("VP completeness", num(s, "vp_completeness", 1, 100, " %"));
  row("Viewpoints observed / expected", std::to_string(s.value("vp_observed", 0)) + " / " +
                                            std::to_string(s.value("vp_expected", 0)));
  row("Collisions", std::to_string(s.value("collisions", 0)));
  row("Recoveries", std::to_string(s.value("recoveries", 0)));
  if (s.contains("objects")) {
    const auto& o = s["objects"];
    row("Objects mapped / ground truth / false positives",
        std::to_string(o.value("mapped", 0)) + " / " + std::to_string(o.value("gt", 0)) + " / " +
            std::to_string(o.value("false_positive", 0)));
  }
  if (s.contains("object_map")) {
    row("Object map completeness (2.5 cm)",
        num(s["object_map"], "completeness_2p5cm", 2, 100, " %"));
    row("Object map mean error", num(s["object_map"], "mean_error_m", 2, 100, " cm"));
  }
  if (s.contains("background_map")) {
    row("Background completeness (2.5 cm)",
        num(s["background_map"], "completeness_2p5cm", 2, 100, " %"));
    row("Background mean error", num(s["background_map"], "mean_error_m", 2, 100, " cm"));
  }
  if (s.contains("memory")) {
    row("Dense bytes / occupied voxel", num(s["memory"], "dense_bytes_per_occupied_voxel", 0));
  }
  row("Wall time", num(s, "wall_s", 1, 1, " s"));
  row("Real-time factor", num(s, "realtime_factor", 2, 1, "×"));
  h << "</table>";
  if (s.contains("tasks") && s["tasks"].is_object()) {
    h << "<h2>Tasks</h2><table><tr><th>task</th><th>runs</th><th>overruns</th><th>slips</th>"
      << "<th>p50 ms</th><th>p99 ms</th><th>max ms</th></tr>";
    for (const auto& [name, t] : s["tasks"].items()) {
      h << "<tr><td>" << htmlEscape(name) << "</td><td class=\"n\">" << t.value("runs", 0)
        << "</td><td class=\"n\">" << t.value("overruns", 0) << "</td><td class=\"n\">"
        << t.value("slips", 0) << "</td><td class=\"n\">" << num(t, "p50_ms", 3)
        << "</td><td class=\"n\">" << num(t, "p99_ms", 3) << "</td><td class=\"n\">"
        << num(t, "max_ms", 3) << "</td></tr>";
    }
    h << "</table>";
  }
  h << "</div><div><h2>Top-down map</h2>" << img(out_dir, d.topdown_png, "top-down map", "topdown")
    << "</div></div>";

  h << "<h2>Objects (" << d.objects.size() << ")</h2>";
  for (const auto& o : d.objects) {
    h << "<div class=\"obj\"><b>#" << o.id << " " << htmlEscape(o.label) << "</b> — " << o.points
      << " points" << (o.matched ? "" : " <i>(no ground-truth match)</i>") << "<br>"
      << img(out_dir, o.cloud_png, "dense cloud of object " + std::to_string(o.id), "cloud")
      << "<div class=\"sectors\">";
    for (std::size_t m = 0; m < o.sector_jpgs.size(); ++m) {
      h << img(out_dir, o.sector_jpgs[m], "sector " + std::to_string(m), "sector");
    }
    h << "</div></div>";
  }
  // Expected sectors left unobserved (ground truth, simulator only), with how near the path came.
  if (s.contains("vp_sectors") && s["vp_sectors"].is_array()) {
    std::ostringstream rows;
    int n = 0;
    for (const auto& o : s["vp_sectors"]) {
      if (!o.contains("missed")) continue;
      for (const auto& m : o["missed"]) {
        ++n;
        std::ostringstream where;
        where.setf(std::ios::fixed);
        where.precision(2);
        if (m.value("entries", 0) > 0) {
          where.precision(1);
          where << "inside " << m.value("entries", 0) << "×, " << m.value("time_inside_s", 0.0)
                << " s";
        } else if (m.contains("closest_m") && m["closest_m"].is_number()) {
          where << m["closest_m"].get<double>() << " m away at t = " << std::setprecision(1)
                << m.value("closest_t_s", 0.0) << " s";
        } else {
          where << "no path";
        }
        std::ostringstream why;
        if (m.contains("witness") && m["witness"].is_object()) {
          const auto& w = m["witness"];
          why.setf(std::ios::fixed);
          why.precision(2);
          if (w.contains("at") && w["at"].is_array() && w["at"].size() == 2) {
            why << "(" << w["at"][0].get<double>() << ", " << w["at"][1].get<double>() << ") sees "
                << w.value("sees", 0) << " of " << w.value("of", 0) << " samples";
            if (w.contains("pixels") && w.contains("returns"))
              why << ", " << w.value("pixels", 0) << " px, " << w.value("returns", 0)
                  << " LiDAR returns";
          }
          if (w.contains("closest_m") && w["closest_m"].is_number())
            why << "; the robot came within " << w["closest_m"].get<double>() << " m of it";
        }
        rows << "<tr><td>" << htmlEscape(o.value("name", std::string())) << "</td><td>"
             << htmlEscape(o.value("label", std::string())) << "</td><td class=\"n\">"
             << m.value("sector", -1) << "</td><td>" << htmlEscape(where.str()) << "</td><td>"
             << htmlEscape(why.str()) << "</td></tr>";
      }
    }
    if (n > 0) {
      h << "<h2>Sectors not observed (" << n << ")</h2><table><tr><th>object</th><th>label</th>"
        << "<th>sector</th><th>how near the robot came</th><th>why it is expected</th></tr>"
        << rows.str() << "</table>";
    }
  }

  h << "<h2>Events</h2><pre>";
  const std::size_t first = d.events.size() > 200 ? d.events.size() - 200 : 0;
  for (std::size_t i = first; i < d.events.size(); ++i) h << htmlEscape(d.events[i]) << "\n";
  h << "</pre></body></html>\n";
  return h.str();
}

}  // namespace vantage::out
