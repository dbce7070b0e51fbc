#!/usr/bin/env python3
"""Compares two `mpuface eval` report folders made from the same dataset by two binaries.

usage: scripts/compare_reports.py OLD_REPORT_DIR NEW_REPORT_DIR [--tolerance 1e-4]

For a behaviour-preserving change: per matcher, the rank-1 hits of every category must be equal
and every (gallery subject, probe) score of the bob 4-column files within the tolerance; a pair
not compared (NaN: its probe failed to acquire) must be NaN in both, and pairs present in one file
only are reported. Exit 0 when
both hold, 1 otherwise.
"""
import json
import math
import os
import sys


def bob4(path):
    scores = {}
    with open(path) as f:
        for line in f:
            claimed, real, probe, score = line.split()
            scores[(claimed, real, probe)] = float(score)
    return scores


def main(argv):
    args = [a for a in argv[1:] if not a.startswith("--")]
    tol = 1e-4
    if "--tolerance" in argv:
        tol = float(argv[argv.index("--tolerance") + 1])
        args = [a for a in args if a != str(argv[argv.index("--tolerance") + 1])]
    if len(args) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    old_dir, new_dir = args
    old = json.load(open(os.path.join(old_dir, "report.json")))
    new = json.load(open(os.path.join(new_dir, "report.json")))
    ok = True
    for name, om in old["matchers"].items():
        nm = new["matchers"].get(name)
        if nm is None:
            print(f"{name}: missing in {new_dir}")
            ok = False
            continue
        for cat, oc in om["categories"].items():
            nc = nm["categories"].get(cat, {})
            same = oc["hits"] == nc.get("hits") and oc["probes"] == nc.get("probes")
            ok &= same
            print(f"{name:8s} {cat:10s} rank-1 {oc['hits']}/{oc['probes']} -> "
                  f"{nc.get('hits')}/{nc.get('probes')} {'same' if same else 'DIFFERENT'}")
        a = bob4(os.path.join(old_dir, f"scores_{name}.bob4"))
        b = bob4(os.path.join(new_dir, f"scores_{name}.bob4"))
        common = a.keys() & b.keys()
        # A pair not compared (a probe that failed to acquire) is NaN; it must be NaN in both.
        nan_both = sum(1 for k in common if math.isnan(a[k]) and math.isnan(b[k]))
        nan_one = sum(1 for k in common if math.isnan(a[k]) != math.isnan(b[k]))
        finite = [k for k in common if not math.isnan(a[k]) and not math.isnan(b[k])]
        worst = max((abs(a[k] - b[k]) for k in finite), default=0.0)
        over = sum(1 for k in finite if abs(a[k] - b[k]) > tol)
        only = len(a.keys() ^ b.keys())
        ok &= over == 0 and only == 0 and nan_one == 0
        print(f"{name:8s} scores: {len(common)} pairs in both ({nan_both} not compared in both, "
              f"{nan_one} in one only), {only} in one file only, max |diff| {worst:.3g}, "
              f"{over} over {tol:g}")
    print("compare: " + ("identical within tolerance" if ok else "DIFFERENT"))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
