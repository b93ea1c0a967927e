#!/usr/bin/env python3
"""Runs one simulated mission twice (concurrently: lockstep time makes the OS's scheduling
irrelevant) and checks what issue 7 asks of it: the mission completes without a collision,
every expected sector observed, the map complete, and both runs give the same trajectory and
the same maps, byte for byte."""

import argparse
import hashlib
import json
import pathlib
import shutil
import subprocess
import sys


def sha(path: pathlib.Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--vantage", required=True)
    ap.add_argument("--config", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--min-map", type=float, default=0.95)
    ap.add_argument("--min-vp", type=float, default=1.0)
    ap.add_argument("--max-false-positives", type=int, default=-1,
                    help="most object models matching no ground-truth object (-1: no check)")
    args = ap.parse_args()

    work = pathlib.Path(args.work)
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    runs = []
    for name in ("a", "b"):
        out = work / name
        log = open(work / f"{name}.log", "w")
        cmd = [args.vantage, "--config", args.config, "--out", str(out), "--quiet"]
        runs.append((out, subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT), log))
    failures = []
    summaries = []
    for out, proc, log in runs:
        rc = proc.wait()
        log.close()
        summary_path = out / "summary.json"
        if not summary_path.exists():
            print((work / f"{out.name}.log").read_text()[-4000:])
            failures.append(f"run {out.name}: exit {rc}, no summary.json")
            continue
        s = json.loads(summary_path.read_text())
        summaries.append((out, s))
        print(f"run {out.name}: exit {rc}: status {s['status']} runtime {s['runtime_s']:.1f} s, "
              f"path {s['path_length_m']:.1f} m, map {s['map_completeness']:.3f}, "
              f"VP {s['vp_observed']}/{s['vp_expected']}, collisions {s['collisions']}, "
              f"recoveries {s['recoveries']}, RTF {s['realtime_factor']:.2f}")
        if s["status"] != "complete":
            failures.append(f"run {out.name}: status {s['status']} ({s.get('failure')})")
        if rc != 0:
            failures.append(f"run {out.name}: exit code {rc}")
        if s["collisions"] != 0:
            failures.append(f"run {out.name}: {s['collisions']} collisions")
        if s["map_completeness"] < args.min_map:
            failures.append(f"run {out.name}: map_completeness {s['map_completeness']:.3f} "
                            f"< {args.min_map}")
        if s["vp_completeness"] < args.min_vp:
            failures.append(f"run {out.name}: vp_completeness {s['vp_completeness']:.3f} "
                            f"< {args.min_vp}")
        # Every reported model is listed with its box and the ground-truth object it is.
        models = s.get("models", [])
        if len(models) != s["objects"]["mapped"]:
            failures.append(f"run {out.name}: {len(models)} models listed, "
                            f"{s['objects']['mapped']} mapped")
        for m in models:
            box = m.get("box", [])
            if len(box) != 6 or any(box[i] > box[i + 3] for i in range(3)):
                failures.append(f"run {out.name}: model {m.get('id')} has box {box}")
        fp = s["objects"]["false_positive"]
        if args.max_false_positives >= 0 and fp > args.max_false_positives:
            failures.append(f"run {out.name}: {fp} false-positive object models "
                            f"> {args.max_false_positives}")
        for f in ("trajectory.csv", "events.log", "occupancy.bt", "background.ply",
                  "report.html", "topdown.png"):
            if not (out / f).exists() or (out / f).stat().st_size == 0:
                failures.append(f"run {out.name}: {f} missing or empty")
        if sha(out / "trajectory.csv") != s["trajectory_sha256"]:
            failures.append(f"run {out.name}: trajectory_sha256 does not match trajectory.csv")

    if len(summaries) == 2:
        (a, sa), (b, sb) = summaries
        if sa["trajectory_sha256"] != sb["trajectory_sha256"]:
            failures.append("determinism: trajectory_sha256 differs between the two runs")
        maps = ["occupancy.bt", "background.ply"] + sorted(
            str(p.relative_to(a)) for p in (a / "objects").glob("*.ply"))
        for m in maps:
            if not (b / m).exists() or sha(a / m) != sha(b / m):
                failures.append(f"determinism: {m} differs between the two runs")
        for k in ("runtime_s", "path_length_m", "map_completeness", "vp_observed", "objects"):
            if sa[k] != sb[k]:
                failures.append(f"determinism: {k} differs: {sa[k]} vs {sb[k]}")
    for f in failures:
        print("FAIL:", f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
