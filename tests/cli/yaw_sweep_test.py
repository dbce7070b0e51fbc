#!/usr/bin/env python3
"""A yaw sweep of the built-in face: 0-90 degrees in 15-degree steps to both sides.

    yaw_sweep_test.py MPUFACE WORK_DIR

`mpuface synth` captures 8 subjects frontal (the gallery) and turned by -90..90 degrees
(categories yaw<D>), `mpuface eval` identifies every turned probe. Up to 45 degrees either way
every probe must be acquired and identified at rank 1; past it the rank-1 rates are printed (the
half faces of the profiles are not identified yet) and every probe must be either matched or
refused with a reason, never lost.
"""
import json
import os
import shutil
import subprocess
import sys

YAWS = list(range(-90, 91, 15))


def fail(why):
    sys.exit("yaw_sweep_test: " + why)


def main(binary, work):
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    data, out = os.path.join(work, "sweep"), os.path.join(work, "report")
    env = dict(os.environ, OMP_WAIT_POLICY="passive")
    categories = ",".join(["frontal1"] + [f"yaw{y}" for y in YAWS])
    r = subprocess.run([binary, "synth", "--subjects", "8", "--seed", "3", "--categories",
                        categories, "--out", data], capture_output=True, text=True, env=env)
    if r.returncode != 0:
        fail(f"synth: {r.stderr}")
    r = subprocess.run([binary, "eval", "--dataset", data, "--matchers", "adaptive", "--out", out,
                        "--no-plots"], capture_output=True, text=True, env=env, timeout=900)
    if r.returncode != 0:
        fail(f"eval: exit {r.returncode}: {r.stderr[-2000:]}")
    report = json.load(open(os.path.join(out, "report.json")))
    per = report["matchers"]["adaptive"]["categories"]
    failures = report["probes"]["failures"]
    line = []
    for y in YAWS:
        c = per.get(f"yaw{y}")
        if not c or c["probes"] != 8:
            fail(f"yaw {y}: expected 8 probes in the report, got {c and c['probes']}")
        lost = [f for f in failures if f["label"].endswith(f"_yaw{y}")]
        if abs(y) <= 45:
            if lost:
                fail(f"yaw {y}: {len(lost)} probes not acquired, e.g. {lost[0]['landmarks'][:300]}")
            if c["hits"] != 8:
                fail(f"yaw {y}: rank-1 {c['hits']} of 8")
        for f in lost:
            if not f["landmarks"].startswith("failed:") or len(f["landmarks"]) < 40:
                fail(f"{f['label']}: refused without a reason: {f['landmarks']!r}")
        line.append(f"{y:+d}: {c['hits']}/8")
    print("rank-1 by yaw (deg): " + ", ".join(line))


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(*sys.argv[1:])
