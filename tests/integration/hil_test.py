#!/usr/bin/env python3
"""Hardware in the loop, end to end on one machine: `vantage-sim hil` sends the simulated
OS-1-128's UDP packets and publishes odometry, the panorama and its detector's masks over DDS
(ROS 2 names), and
`vantage` with platform hil runs its task table on the realtime clock against them — the real
Ouster decoder on a real socket, the safety task's cmd_vel back over DDS to the simulated
base. The robot must map and drive: scans, frames and their detections arrive, object models
are built, viewpoints are reached and it moves."""

import argparse
import csv
import json
import math
import os
import pathlib
import shutil
import socket
import subprocess
import sys
import time


def free_udp_port():
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--vantage", required=True)
    ap.add_argument("--sim", required=True)
    ap.add_argument("--config", required=True)
    ap.add_argument("--dds-config", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--seconds", type=float, default=25.0)
    args = ap.parse_args()

    work = pathlib.Path(args.work)
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    port = free_udp_port()
    domain = 10 + os.getpid() % 70  # apart from the unit tests' domains (91, 100-208)
    meta = work / "os1_128.json"
    sim_log = open(work / "sim.log", "w")
    sim = subprocess.Popen(
        [args.sim, "hil", "--scene", "construction", "--port", str(port), "--domain",
         str(domain), "--dds-config", args.dds_config, "--metadata-out", str(meta),
         "--duration", str(args.seconds + 60)],
        stdout=sim_log, stderr=subprocess.STDOUT)
    try:
        t0 = time.monotonic()
        while not meta.exists():
            if sim.poll() is not None or time.monotonic() - t0 > 60:
                print((work / "sim.log").read_text())
                sys.exit("vantage-sim hil did not start")
            time.sleep(0.1)
        out = work / "out"
        cmd = [args.vantage, "--config", args.config, "--out", str(out), "--quiet",
               "--duration-s", str(args.seconds),
               "--set", "mission.platform=hil",
               "--set", f"hardware.ouster_metadata={meta}",
               "--set", "hardware.ouster_bind=127.0.0.1",
               "--set", f"hardware.ouster_lidar_port={port}",
               "--set", f"dds.domain_id={domain}",
               "--set", f"dds.config_file={args.dds_config}",
               # The construction site, 12 x 8 m (a robot's mission file names its bounds).
               "--set", "planning.grid.bounds.min_x_m=-0.5",
               "--set", "planning.grid.bounds.min_y_m=-0.5",
               "--set", "planning.grid.bounds.max_x_m=12.5",
               "--set", "planning.grid.bounds.max_y_m=8.5"]
        with open(work / "vantage.log", "w") as log:
            rc = subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT,
                                timeout=args.seconds + 120).returncode
    finally:
        sim.terminate()
        try:
            sim.wait(timeout=30)
        except subprocess.TimeoutExpired:
            sim.kill()
    sim_text = (work / "sim.log").read_text()
    print(sim_text)
    print((work / "vantage.log").read_text()[-2000:])

    failures = []
    summary = json.loads((out / "summary.json").read_text())
    if summary["status"] != "aborted" or "--duration-s" not in (summary["failure"] or ""):
        failures.append(f"status {summary['status']} ({summary['failure']}), rc {rc}")
    m = summary["mapping"]
    if m["scans"] < 5 * args.seconds:  # 10 Hz sensor; half may be lost on a loaded machine
        failures.append(f"only {m['scans']} scans in {args.seconds} s")
    if m["frames_fused"] < args.seconds:  # 2 Hz camera
        failures.append(f"only {m['frames_fused']} camera frames fused")
    if m["measurements"] < 10:  # detections on rt/detections, paired with their frames
        failures.append(f"only {m['measurements']} object measurements")
    models = sorted(p.name for p in (out / "objects").glob("*.ply"))
    if not models:
        failures.append("no object model")
    if summary["memory"]["occupied_voxels"] < 1000:
        failures.append(f"only {summary['memory']['occupied_voxels']} occupied voxels")
    if summary["path_length_m"] < 1.0:
        failures.append(f"path {summary['path_length_m']:.2f} m: the base did not follow cmd_vel")
    rows = list(csv.DictReader(open(out / "trajectory.csv")))
    d = math.hypot(float(rows[-1]["x"]) - float(rows[0]["x"]),
                   float(rows[-1]["y"]) - float(rows[0]["y"]))
    if d < 0.5:
        failures.append(f"the robot ended {d:.2f} m from its start")
    events = (out / "events.log").read_text()
    if "viewpoint_reached" not in events:
        failures.append("no viewpoint reached")
    cmds = [int(w) for line in sim_text.splitlines() if "velocity commands received" in line
            for w in [line.split(" camera frames, ")[1].split()[0]]]
    if not cmds or cmds[0] < 10 * args.seconds:
        failures.append(f"vantage-sim received {cmds} velocity commands")
    if failures:
        for f in failures:
            print("FAIL:", f)
        sys.exit(1)
    print(f"hil: {m['scans']} scans, {m['frames_fused']} frames fused, "
          f"{m['measurements']} measurements, {len(models)} object models ({', '.join(models)}), "
          f"{summary['path_length_m']:.1f} m driven, {cmds[0]} velocity commands")


if __name__ == "__main__":
    main()
