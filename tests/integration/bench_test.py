#!/usr/bin/env python3
"""tools/bench against the real vantage: short construction runs (the mission time capped, so
they end failed at the limit) of two variants with the same arguments, two seeds, two at once.
The table must hold each run's own figures, the two variants must agree to the trajectory
hash (runs at once change wall time only), a second call must keep the runs, --report must
print the same table, and bad arguments must be refused by name."""

import argparse
import json
import pathlib
import shutil
import subprocess
import sys
import time


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--bench", required=True)
    ap.add_argument("--vantage", required=True)
    ap.add_argument("--work", required=True)
    args = ap.parse_args()
    work = pathlib.Path(args.work)
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    failures = []

    cap = "--set mission.max_mission_time_s=5"
    cmd = [args.bench, "--bin", args.vantage, "--out", str(work), "--missions", "construction",
           "--seeds", "1-2", "--jobs", "2", "--variant", f"ref={cap}", "--variant", f"same={cap}"]
    first = subprocess.run(cmd, capture_output=True, text=True)
    print(first.stdout, first.stderr)
    if first.returncode != 0:
        print(f"FAIL: tools/bench exit {first.returncode}")
        return 1

    runs = json.loads((work / "bench.json").read_text())
    if len(runs) != 4:
        failures.append(f"bench.json has {len(runs)} runs, want 4")
    by = {(r["variant"], r["seed"]): r for r in runs}
    for (variant, seed), r in sorted(by.items()):
        s = json.loads((work / variant / f"construction_{seed}" / "summary.json").read_text())
        if r["vp_observed"] != s["vp_observed"] or r["trajectory_sha256"] != s["trajectory_sha256"]:
            failures.append(f"{variant} seed {seed}: bench.json differs from its summary.json")
        if s["status"] != "failed" or s["runtime_s"] > 5.5:
            failures.append(f"{variant} seed {seed}: the 5 s cap did not hold ({s['status']}, "
                            f"{s['runtime_s']} s)")
        if s["vp_expected"] <= 0:
            failures.append(f"{variant} seed {seed}: no expected sectors")
    for seed in (1, 2):
        a, b = by.get(("ref", seed)), by.get(("same", seed))
        if not a or not b or a["trajectory_sha256"] != b["trajectory_sha256"]:
            failures.append(f"seed {seed}: the same arguments gave different trajectories")
    if by.get(("ref", 1), {}).get("trajectory_sha256") == \
            by.get(("ref", 2), {}).get("trajectory_sha256"):
        failures.append("seeds 1 and 2 gave the same trajectory: the seed did not reach vantage")

    table = (work / "bench.md").read_text()
    ref = [by[("ref", s)] for s in (1, 2)]
    vp = sum(r["vp_observed"] for r in ref)
    expected = sum(r["vp_expected"] for r in ref)
    row = (f"| ref | construction | 0/2 | {vp}/{expected} | "
           f"{ref[0]['vp_observed']} {ref[1]['vp_observed']} |")
    if row not in table:
        failures.append(f"table lacks the row '{row}':\n{table}")
    if f"| same | 0/2 | {vp}/{expected} | 1.000 |" not in table:
        failures.append(f"table lacks the ratio 1.000 of the same arguments:\n{table}")

    # Again: every run is kept, none runs.
    t0 = time.monotonic()
    second = subprocess.run(cmd, capture_output=True, text=True)
    if second.returncode != 0 or second.stdout.count(": kept") != 4:
        failures.append(f"second call did not keep the 4 runs:\n{second.stdout}{second.stderr}")
    if time.monotonic() - t0 > 10:
        failures.append("second call took over 10 s: it ran the missions again")
    if (work / "bench.md").read_text() != table:
        failures.append("second call changed the table")

    report = subprocess.run([args.bench, "--report", str(work)], capture_output=True, text=True)
    if report.returncode != 0 or report.stdout != table:
        failures.append(f"--report printed another table:\n{report.stdout}{report.stderr}")

    # Bad input: refused, naming what was wrong, nothing run.
    for bad, says in ((["--seeds", "4-1"], "bad seed range '4-1'"),
                      (["--missions", "atlantis"], "no mission 'atlantis'"),
                      (["--variant", "novalue"], "bad variant 'novalue'"),
                      (["--variant", "a=", "--variant", "a="], "variant names repeat"),
                      (["--bin", str(work / "nothing")], "no vantage binary")):
        base = [args.bench, "--bin", args.vantage, "--out", str(work / "bad")]
        if bad[0] == "--bin":
            base = [args.bench, "--out", str(work / "bad")]
        r = subprocess.run(base + bad, capture_output=True, text=True)
        if r.returncode == 0 or says not in r.stderr:
            failures.append(f"{' '.join(bad)}: exit {r.returncode}, stderr {r.stderr!r}, "
                            f"want an error with {says!r}")
    if (work / "bad").exists():
        failures.append("a refused call left output behind")

    for f in failures:
        print("FAIL:", f)
    print("bench test:", "FAILED" if failures else "passed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
