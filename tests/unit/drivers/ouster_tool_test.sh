#!/usr/bin/env bash
# vantage-ouster on the shared OS-1-64 recording: info's JSON keys and counts, xyz's CSV/PLY
# columns, replay's send counts. Exit 77 (skipped) when the recording is absent.
#   ouster_tool_test.sh VANTAGE_OUSTER DATA_DIR WORK_DIR
set -euo pipefail
tool=$1 data=$2 work=$3
meta=$data/OS-1-64_sensor_config_reduced.json
pcap=$data/OS-1-64_1024x10_fw20.pcap
if [ ! -f "$meta" ] || [ ! -f "$pcap" ]; then
  echo "skipped: shared Ouster recording absent under $data"
  exit 77
fi
rm -rf "$work" && mkdir -p "$work"
"$tool" info --meta "$meta" --pcap "$pcap" >"$work/info.json"
"$tool" xyz --meta "$meta" --pcap "$pcap" --frame 0 --out "$work/f0.csv" 2>"$work/xyz.json"
"$tool" xyz --meta "$meta" --pcap "$pcap" --frame 0 --out "$work/f0.ply" 2>/dev/null
"$tool" replay --meta "$meta" --pcap "$pcap" --to 127.0.0.1:47502 --rate 0 >"$work/replay.json"
if "$tool" xyz --meta "$meta" --pcap "$pcap" --frame 5 --out "$work/none.csv" 2>/dev/null; then
  echo "FAIL: xyz of a missing frame succeeded"; exit 1
fi
python3 - "$work" <<'PY'
import json, sys
w = sys.argv[1]
info = json.load(open(f"{w}/info.json"))
for k in ["prod_line", "profile", "columns_per_frame", "pixels_per_column", "lidar_packets",
          "imu_packets", "frames", "frame_ids", "errors"]:
    assert k in info, f"info lacks {k}"
assert info["profile"] == "LEGACY", info
assert info["columns_per_frame"] == 1024 and info["pixels_per_column"] == 64, info
assert info["lidar_packets"] == 64 and info["imu_packets"] == 11, info
assert info["frames"] == 1 and info["frame_ids"] == [189], info
assert all(v == 0 for v in info["errors"].values()), info["errors"]
lines = open(f"{w}/f0.csv").read().splitlines()
assert lines[0] == "row,col,range_mm,x,y,z", lines[0]
rows = [l.split(",") for l in lines[1:]]
assert len(rows) > 10000, len(rows)
for r in rows[:2000]:
    row, col, rng = int(r[0]), int(r[1]), int(r[2])
    x, y, z = map(float, r[3:])
    assert 0 <= row < 64 and 0 <= col < 1024 and rng > 0
    # the point is about range away from the sensor origin (beam offsets are centimetres)
    assert abs((x*x + y*y + (z - 0.03618)**2) ** 0.5 - rng / 1000) < 0.05, r
ply = open(f"{w}/f0.ply").read().splitlines()
assert ply[0] == "ply" and f"element vertex {len(rows)}" in ply, ply[:8]
summary = json.loads(open(f"{w}/xyz.json").read().strip().splitlines()[-1])
assert summary["points"] == len(rows), summary
rep = json.load(open(f"{w}/replay.json"))
assert rep["lidar_sent"] == 64 and rep["imu_sent"] == 11, rep
print("ouster tool ok:", summary)
PY
