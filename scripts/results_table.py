#!/usr/bin/env python3
"""Table 1 side by side: mean +- sd of rank-1 over several `mpuface eval` reports.

    scripts/results_table.py REPORT.json [REPORT.json ...]

Prints a Markdown table, one row a probe category in the paper's words (Hu & Liu Table 1 order),
one column a matcher, each cell "mean +- sd" of the rank-1 % over the reports (the seeds), then
the per-seed counts k/n, EER and ms per match. Standard library only.
"""
import json
import statistics
import sys

ROWS = [("frontal2", "neutral"), ("arriba", "looking up"), ("abajo", "looking down"),
        ("sonrisa", "smiling"), ("gesto", "random gesture"), ("risa", "laugh"),
        ("izquierda", "left profile"), ("derecha", "right profile")]


def load(path):
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        sys.exit(f"results_table.py: {path}: {e}")


def cell(values):
    if not values:
        return "-"
    if len(values) == 1:
        return f"{values[0]:.1f}"
    return f"{statistics.mean(values):.1f} ± {statistics.stdev(values):.1f}"


def main(paths):
    if not paths:
        sys.exit(__doc__)
    reports = [load(p) for p in paths]
    matchers = []
    for r in reports:
        for name in r.get("matchers", {}):
            if name not in matchers:
                matchers.append(name)
    seeds = ", ".join(str(r.get("seed")) for r in reports)
    print(f"| probes (seeds {seeds}) | " + " | ".join(matchers) + " |")
    print("|:---|" + "---:|" * len(matchers))
    for category, label in ROWS:
        cells, present = [], False
        for m in matchers:
            values, counts = [], []
            for r in reports:
                c = r["matchers"].get(m, {}).get("categories", {}).get(category)
                if c and c.get("probes"):
                    present = True
                    values.append(100.0 * c["rank1"])
                    counts.append(f"{c['hits']}/{c['probes']}")
            cells.append(cell(values) + (f" ({', '.join(counts)})" if counts else ""))
        if present:
            print(f"| {label} | " + " | ".join(cells) + " |")
    for key, label, scale in (("eer", "EER %", 100.0), ("fnmr_at_fmr_0.001", "FNMR @ FMR 0.1 % (%)", 100.0),
                              ("ms_per_match", "ms per match", 1.0)):
        cells = []
        for m in matchers:
            values = [scale * r["matchers"][m][key] for r in reports
                      if m in r["matchers"] and r["matchers"][m].get(key) is not None]
            cells.append(cell(values) if key != "ms_per_match" else
                         (f"{statistics.mean(values):.2f}" if values else "-"))
        print(f"| {label} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main(sys.argv[1:])
