#!/usr/bin/env python3
"""Enroll a synthetic face set with the Python module and plot its CMC (rank-k identification).

    PYTHONPATH=build/python examples/python/cmc.py [--subjects 10] [--out out/python_cmc]

Makes the dataset with `mpuface synth` (the binary from $MPUFACE_CLI, else build/bin/mpuface),
enrolls each subject's frontal1 capture, identifies every other non-profile capture, and writes
cmc.png (matplotlib) and prints rank-1.
"""
import argparse
import glob
import os
import subprocess

import mpuface

parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
parser.add_argument("--subjects", type=int, default=10)
parser.add_argument("--out", default="out/python_cmc")
args = parser.parse_args()

cli = os.environ.get("MPUFACE_CLI", "build/bin/mpuface")
data = os.path.join(args.out, "data")
subprocess.run([cli, "synth", "--subjects", str(args.subjects), "--seed", "3", "--categories",
                "frontal1,frontal2,sonrisa,arriba", "--out", data], check=True,
               capture_output=True)

# The gallery: one template a subject.
db = os.path.join(args.out, "gallery.db")
if os.path.exists(db):
    os.remove(db)
engine = mpuface.Engine(db)
for path in sorted(glob.glob(os.path.join(data, "*_frontal1.ply"))):
    subject = os.path.basename(path).split("_")[0]
    engine.enroll(path, subject)

# Every other capture identified; the rank of its mate (None: not acquired or not ranked).
ranks = []
for path in sorted(glob.glob(os.path.join(data, "*.ply"))):
    if path.endswith("_frontal1.ply"):
        continue
    subject = os.path.basename(path).split("_")[0]
    try:
        result = engine.identify(path, k=0)
    except mpuface.Error as e:
        print(f"{os.path.basename(path)}: not acquired ({e.code})")
        ranks.append(None)
        continue
    ranks.append(next((c.rank for c in result.candidates if c.subject == subject), None))

n = len(ranks)
cmc = [sum(1 for r in ranks if r is not None and r <= k) / n for k in range(1, args.subjects + 1)]
print(f"{n} probes, rank-1 {100 * cmc[0]:.1f} %")

import matplotlib  # noqa: E402  (after the work: a missing matplotlib still gives the figures)

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

plt.figure(figsize=(5, 3.5))
plt.plot(range(1, len(cmc) + 1), [100 * c for c in cmc], marker="o")
plt.xlabel("rank")
plt.ylabel("identified (%)")
plt.ylim(0, 101)
plt.xticks(range(1, len(cmc) + 1))
plt.title(f"CMC, {args.subjects} subjects (mpuface {mpuface.__version__.split()[0]})")
plt.grid(alpha=0.3)
plt.tight_layout()
png = os.path.join(args.out, "cmc.png")
plt.savefig(png, dpi=120)
print(f"wrote {png}")
