// vantage-ouster: what is in an Ouster recording (info), its points (xyz), and sending it back
// onto the network with its original timing (replay).
//   vantage-ouster info   --meta M --pcap P
//   vantage-ouster xyz    --meta M --pcap P --frame K --out F.csv|F.ply
//   vantage-ouster replay --meta M --pcap P --to HOST:PORT [--rate R] [--imu-port N]
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "drivers/ouster/ouster_driver.h"
#include "drivers/ouster/pcap_source.h"

using namespace vantage;
using namespace vantage::ouster;

namespace {

std::unique_ptr<OusterDriver> openPcap(const Metadata& m, const std::string& pcap) {
  return std::make_unique<OusterDriver>(
      m, std::make_unique<PcapSource>(pcap, m.udp_port_lidar, m.udp_port_imu,
                                      PacketFormat(m).packetSize()));
}

// Runs the whole recording through the driver; on_scan sees every delivered scan in order.
template <class F>
void forEachScan(OusterDriver& d, F&& on_scan) {
  for (;;) {
    const ReadResult r = d.poll(256, 0);
    while (auto s = d.popScan()) {
      if (!on_scan(*s)) return;
    }
    if (r == ReadResult::End) break;
  }
  while (auto s = d.popScan()) {
    if (!on_scan(*s)) return;
  }
}

int info(const Metadata& m, const std::string& pcap) {
  auto d = openPcap(m, pcap);
  nlohmann::json frame_ids = nlohmann::json::array();
  forEachScan(*d, [&](const LidarScan& s) {
    if (s.complete) frame_ids.push_back(s.frame_id);
    return true;
  });
  const OusterCounters& k = d->counters();
  nlohmann::json j;
  j["prod_line"] = m.prod_line;
  j["profile"] = profileName(m.udp_profile_lidar);
  j["columns_per_frame"] = m.columns_per_frame;
  j["pixels_per_column"] = m.pixels_per_column;
  j["lidar_packets"] = k.lidar_packets;
  j["imu_packets"] = k.imu_packets;
  j["frames"] = k.complete_frames;
  j["frame_ids"] = frame_ids;
  j["incomplete_frames"] = k.incomplete_frames;
  nlohmann::json errors = nlohmann::json::object();
  for (const auto& [name, n] : k.errors()) errors[name] = n;
  errors["unknown_packets"] = d->unknownPackets();
  j["errors"] = errors;
  std::cout << j.dump(2) << "\n";
  return 0;
}

int xyz(const Metadata& m, const std::string& pcap, int frame, const std::string& out) {
  const bool ply = out.size() > 4 && out.substr(out.size() - 4) == ".ply";
  const bool csv = out.size() > 4 && out.substr(out.size() - 4) == ".csv";
  if (!ply && !csv) {
    std::cerr << "vantage-ouster xyz: --out must end in .csv or .ply: " << out << "\n";
    return 1;
  }
  auto d = openPcap(m, pcap);
  std::optional<LidarScan> chosen;
  int seen = 0;
  forEachScan(*d, [&](LidarScan& s) {
    if (!s.complete) return true;
    if (seen++ == frame) {
      chosen = std::move(s);
      return false;
    }
    return true;
  });
  if (!chosen) {
    std::cerr << "vantage-ouster xyz: the recording has " << seen << " complete frames; frame "
              << frame << " does not exist\n";
    return 2;
  }
  const LidarScan& s = *chosen;
  struct Row {
    int row, col;
    long range_mm;
    Vec3f p;
  };
  std::vector<Row> rows;
  for (int r = 0; r < s.rows; ++r) {
    for (int c = 0; c < s.columns; ++c) {
      const std::size_t i = s.index(r, c);
      if (!s.column_valid[c] || s.range_m[i] <= 0) continue;
      rows.push_back({r, c, std::lround(s.range_m[i] * 1000.0), s.S_points[i]});
    }
  }
  const std::string tmp = out + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary);
    if (!f) {
      std::cerr << "vantage-ouster xyz: cannot write " << out << "\n";
      return 1;
    }
    char line[160];
    if (csv) {
      f << "row,col,range_mm,x,y,z\n";
      for (const Row& q : rows) {
        std::snprintf(line, sizeof(line), "%d,%d,%ld,%.6f,%.6f,%.6f\n", q.row, q.col, q.range_mm,
                      q.p.x(), q.p.y(), q.p.z());
        f << line;
      }
    } else {
      f << "ply\nformat ascii 1.0\ncomment vantage-ouster frame " << s.frame_id
        << ", sensor frame, metres\nelement vertex " << rows.size()
        << "\nproperty float x\nproperty float y\nproperty float z\nproperty ushort row\n"
           "property ushort col\nproperty uint range_mm\nend_header\n";
      for (const Row& q : rows) {
        std::snprintf(line, sizeof(line), "%.6f %.6f %.6f %d %d %ld\n", q.p.x(), q.p.y(), q.p.z(),
                      q.row, q.col, q.range_mm);
        f << line;
      }
    }
    if (!f) {
      std::cerr << "vantage-ouster xyz: write failed: " << out << "\n";
      return 1;
    }
  }
  std::rename(tmp.c_str(), out.c_str());  // a crash never leaves a torn file

  Eigen::AlignedBox3f box;
  std::vector<long> ranges;
  for (const Row& q : rows) {
    box.extend(q.p);
    ranges.push_back(q.range_mm);
  }
  long median = 0;
  if (!ranges.empty()) {
    std::nth_element(ranges.begin(), ranges.begin() + ranges.size() / 2, ranges.end());
    median = ranges[ranges.size() / 2];
  }
  nlohmann::json j;
  j["frame_id"] = s.frame_id;
  j["points"] = rows.size();
  j["valid_pixel_share"] =
      static_cast<double>(rows.size()) / (static_cast<double>(s.rows) * s.columns);
  j["median_range_mm"] = median;
  if (!rows.empty()) {
    j["bbox_min_m"] = {box.min().x(), box.min().y(), box.min().z()};
    j["bbox_max_m"] = {box.max().x(), box.max().y(), box.max().z()};
  }
  std::cerr << j.dump() << "\n";
  return 0;
}

int replay(const Metadata& m, const std::string& pcap, const std::string& to, double rate,
           int imu_port) {
  const auto colon = to.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == to.size()) {
    std::cerr << "vantage-ouster replay: --to must be HOST:PORT, got '" << to << "'\n";
    return 1;
  }
  ReplayOptions opt;
  opt.rate = rate;
  try {
    opt.lidar_port = std::stoi(to.substr(colon + 1));
  } catch (...) {
    opt.lidar_port = -1;
  }
  if (opt.lidar_port <= 0 || opt.lidar_port > 65535) {
    std::cerr << "vantage-ouster replay: bad port in '" << to << "'\n";
    return 1;
  }
  opt.imu_port = imu_port > 0 ? imu_port : opt.lidar_port + 1;
  const ReplayStats st = replayPcap(pcap, m, to.substr(0, colon), opt);
  nlohmann::json j;
  j["lidar_sent"] = st.lidar_sent;
  j["imu_sent"] = st.imu_sent;
  j["skipped"] = st.skipped;
  j["send_failed"] = st.send_failed;
  j["recorded_duration_s"] = st.duration_s;
  std::cout << j.dump(2) << "\n";
  return st.send_failed == 0 ? 0 : 3;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"vantage-ouster: inspect, export and replay Ouster recordings"};
  app.require_subcommand(1);
  std::string meta, pcap, out, to;
  int frame = 0, imu_port = 0;
  double rate = 1.0;
  auto addCommon = [&](CLI::App* c) {
    c->add_option("--meta", meta, "sensor metadata JSON (flat or nested layout)")
        ->required()
        ->check(CLI::ExistingFile);
    c->add_option("--pcap", pcap, "recording")->required()->check(CLI::ExistingFile);
  };
  CLI::App* info_cmd = app.add_subcommand("info", "print what the recording holds, as JSON");
  addCommon(info_cmd);
  CLI::App* xyz_cmd = app.add_subcommand("xyz", "write one frame's points (sensor frame, m)");
  addCommon(xyz_cmd);
  xyz_cmd->add_option("--frame", frame, "index of the complete frame (0 = first)")
      ->check(CLI::NonNegativeNumber);
  xyz_cmd->add_option("--out", out, "output .csv (row,col,range_mm,x,y,z) or .ply")->required();
  CLI::App* replay_cmd = app.add_subcommand("replay", "send the packets with their timing");
  addCommon(replay_cmd);
  replay_cmd->add_option("--to", to, "HOST:PORT for lidar packets")->required();
  replay_cmd->add_option("--rate", rate, "speed factor (0 = as fast as possible)")
      ->check(CLI::NonNegativeNumber);
  replay_cmd->add_option("--imu-port", imu_port, "port for IMU packets (default PORT + 1)");
  CLI11_PARSE(app, argc, argv);

  try {
    const Metadata m = loadMetadataFile(meta);
    if (info_cmd->parsed()) return info(m, pcap);
    if (xyz_cmd->parsed()) return xyz(m, pcap, frame, out);
    if (replay_cmd->parsed()) return replay(m, pcap, to, rate, imu_port);
  } catch (const std::exception& e) {
    std::cerr << "vantage-ouster: " << e.what() << "\n";
    return 1;
  }
  return 1;
}
