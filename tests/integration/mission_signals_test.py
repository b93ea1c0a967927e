#!/usr/bin/env python3
"""A mission survives being stopped: SIGTERM (systemctl stop) aborts cleanly with every output
written; SIGTERM while the outputs are written still leaves the maps and the summary, without
the evaluation; a robot stuck in one place fails the mission with its outputs written; kill -9
leaves the last checkpoint — whole files that parse, never torn ones."""

import argparse
import json
import pathlib
import shutil
import signal
import subprocess
import sys
import time


def wait_for(pred, timeout_s):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout_s:
        if pred():
            return True
        time.sleep(0.2)
    return False


def start(args, out, extra):
    cmd = [args.vantage, "--config", args.config, "--out", str(out), "--quiet",
           "--set", "output.checkpoint_period_s=2"] + extra
    log = open(str(out) + ".log", "w")
    return subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT)


def checkpoint_ok(out):
    s = out / "summary.json"
    if not s.exists():
        return False
    try:
        j = json.loads(s.read_text())
    except json.JSONDecodeError:
        return False
    return j.get("status") == "running" and j.get("checkpoint_t_s", 0) >= 4


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--vantage", required=True)
    ap.add_argument("--config", required=True)
    ap.add_argument("--work", required=True)
    args = ap.parse_args()
    work = pathlib.Path(args.work)
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    failures = []

    # SIGTERM: a clean abort. The folder holds a previous run's object, which must not linger.
    out = work / "term"
    (out / "objects").mkdir(parents=True)
    (out / "objects" / "999_chair.ply").write_text("a previous run's object\n")
    p = start(args, out, [])
    if not wait_for(lambda: checkpoint_ok(out), 300):
        failures.append("SIGTERM run: no checkpoint within 300 s")
    p.send_signal(signal.SIGTERM)
    rc = p.wait(timeout=300)
    s = json.loads((out / "summary.json").read_text())
    print(f"SIGTERM: exit {rc}, status {s['status']}, failure {s['failure']}")
    if rc != 1 or s["status"] != "aborted" or "SIGTERM" not in (s["failure"] or ""):
        failures.append(f"SIGTERM run: exit {rc}, status {s['status']}, failure {s['failure']}")
    for f in ("report.html", "occupancy.bt", "background.ply", "trajectory.csv", "events.log"):
        if not (out / f).exists():
            failures.append(f"SIGTERM run: {f} missing")
    if (out / "objects" / "999_chair.ply").exists():
        failures.append("SIGTERM run: a previous run's object is still in objects/")
    if not list((out / "objects").glob("*.ply")):
        failures.append("SIGTERM run: no object written")

    # SIGTERM after the mission ended, while the outputs are written: the maps and the summary
    # are written, the evaluation against the ground truth is skipped.
    out = work / "term_output"
    p = start(args, out, ["--duration-s", "6"])
    log = pathlib.Path(str(out) + ".log")
    if not wait_for(lambda: "writing the outputs" in log.read_text(), 300):
        failures.append("SIGTERM in the output phase: the output phase did not start")
    p.send_signal(signal.SIGTERM)
    rc = p.wait(timeout=300)
    s = json.loads((out / "summary.json").read_text())
    print(f"SIGTERM in the output phase: exit {rc}, status {s['status']}, "
          f"output_interrupted {s.get('output_interrupted')}")
    if rc != 1 or s["status"] != "aborted" or "--duration-s" not in (s["failure"] or ""):
        failures.append(f"SIGTERM in the output phase: exit {rc}, status {s['status']}, "
                        f"failure {s['failure']}")
    if "evaluation" not in (s.get("output_interrupted") or ""):
        failures.append("SIGTERM in the output phase: summary.json does not say what was skipped")
    for f in ("report.html", "occupancy.bt", "background.ply", "trajectory.csv", "events.log"):
        if not (out / f).exists():
            failures.append(f"SIGTERM in the output phase: {f} missing")

    # A robot that stays in one place fails the mission, with the maps so far written. Here
    # "one place" is the whole site (a 100 m radius), so any run is stuck after 5 s.
    out = work / "stuck"
    p = start(args, out,
              ["--set", "mission.stuck_timeout_s=5", "--set", "mission.stuck_radius_m=100"])
    rc = p.wait(timeout=300)
    s = json.loads((out / "summary.json").read_text())
    print(f"stuck: exit {rc}, status {s['status']}, runtime {s['runtime_s']} s, "
          f"failure {s['failure']}")
    if rc != 1 or s["status"] != "failed" or not (s["failure"] or "").startswith("stuck: "):
        failures.append(f"stuck run: exit {rc}, status {s['status']}, failure {s['failure']}")
    elif not 5.0 <= s["runtime_s"] <= 6.0:
        failures.append(f"stuck run: failed at {s['runtime_s']} s, not just after 5 s")
    events = (out / "events.log").read_text() if (out / "events.log").exists() else ""
    if "exploring -> failed: stuck: " not in events:
        failures.append("stuck run: events.log does not record the failure")
    for f in ("report.html", "occupancy.bt", "background.ply", "trajectory.csv"):
        if not (out / f).exists():
            failures.append(f"stuck run: {f} missing")

    # kill -9: the last checkpoint is whole.
    out = work / "kill"
    p = start(args, out, [])
    if not wait_for(lambda: checkpoint_ok(out), 300):
        failures.append("kill -9 run: no checkpoint within 300 s")
    time.sleep(1.0)  # likely mid-way through the next checkpoint
    p.kill()
    p.wait()
    try:
        j = json.loads((out / "summary.json").read_text())
        print(f"kill -9: checkpoint at t={j['checkpoint_t_s']} s, map {j['map_completeness']:.3f}")
    except Exception as e:  # noqa: BLE001
        failures.append(f"kill -9: summary.json does not parse: {e}")
    bt = (out / "occupancy.bt").read_bytes() if (out / "occupancy.bt").exists() else b""
    if not bt.startswith(b"# Octomap OcTree binary file") or b"\ndata\n" not in bt:
        failures.append("kill -9: occupancy.bt is missing or not a whole OctoMap file")
    rows = (out / "trajectory.csv").read_text().splitlines() if (out / "trajectory.csv").exists() else []
    if len(rows) < 10 or any(len(r.split(",")) != len(rows[0].split(",")) for r in rows):
        failures.append("kill -9: trajectory.csv missing, short or torn")
    leftovers = [str(f) for f in out.rglob("*") if ".tmp" in f.name]
    if leftovers:
        print("note: temporary files of the interrupted write remain:", leftovers)
    for f in failures:
        print("FAIL:", f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
