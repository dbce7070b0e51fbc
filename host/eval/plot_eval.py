#!/usr/bin/env python3
"""Plots of an mpuface evaluation, drawn with matplotlib (Agg backend).

  plot_eval.py curves.json        -> cmc.png, roc.png, det.png, hist_<matcher>.png
  plot_eval.py --scale scale.json -> scale.png

The PNGs are written next to the JSON file; the names written are printed one a line. Bad
input exits with status 2 and a message naming the file and what is wrong. mpuface writes this
script (embedded in the binary) and its JSON into REPORT_DIR/plots/, so a report can be re-plotted
by hand after editing the script. Needs only python3 and python3-matplotlib (Debian).

Conventions (ISO/IEC 19795-1, bob.measure): scores are similarities; FMR = share of impostor
comparisons at or above the threshold, FNMR = share of genuine comparisons below it; the ROC
shows TAR = 1 - FNMR against FMR; the DET shows FNMR against FMR on normal-deviate axes
(bob.measure.plot.det); the EER is (FMR + FNMR) / 2 where the two are closest.
"""

import functools
import json
import math
import os
import re
import sys
from statistics import NormalDist

DPI = 120
FIGSIZE = (6.0, 4.5)  # inches
DET_TICKS = [0.001, 0.01, 0.05, 0.20, 0.50]  # shares; labelled in %
DET_LIMITS = (0.0005, 0.60)  # the DET axes' range, shares
PROBIT_CLIP = 1e-9  # probit(0) and probit(1) are infinite: clip to [eps, 1 - eps]
_NORMAL = NormalDist()


@functools.lru_cache(maxsize=None)
def pyplot():
    """matplotlib.pyplot on the Agg backend, imported on first use so that bad input fails fast."""
    import matplotlib

    matplotlib.use("Agg")  # no display; must come before pyplot
    import matplotlib.pyplot

    return matplotlib.pyplot


class InputError(Exception):
    """Bad input: reported as 'plot_eval.py: <file>: <what>' with exit status 2."""


def probit(p):
    """The normal deviate of a share (bob.measure's ppndf), clipped so that 0 and 1 stay finite."""
    p = min(max(float(p), PROBIT_CLIP), 1.0 - PROBIT_CLIP)
    return _NORMAL.inv_cdf(p)


def number(value, what):
    """A finite float or NaN (JSON null: a figure the report could not compute)."""
    if value is None:
        return math.nan
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(f"{what} is not a number: {value!r}")
    return float(value)


def numbers(value, what):
    if not isinstance(value, list):
        raise InputError(f"{what} is not a list")
    return [number(v, f"{what}[{i}]") for i, v in enumerate(value)]


def field(obj, key, what):
    if not isinstance(obj, dict) or key not in obj:
        raise InputError(f"{what} has no '{key}'")
    return obj[key]


def safe_name(name, taken):
    """A file-name-safe, unique version of a matcher name ('embree-ray' stays, 'a/b c' -> a_b_c)."""
    base = re.sub(r"[^A-Za-z0-9._-]+", "_", name).strip("._") or "matcher"
    candidate, k = base, 2
    while candidate in taken:
        candidate, k = f"{base}_{k}", k + 1
    taken.add(candidate)
    return candidate


def percent(share):
    return f"{100.0 * share:.3g} %"


def save(fig, out_dir, name, written):
    path = os.path.join(out_dir, name)
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    pyplot().close(fig)
    written.append(path)


def load(path):
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except OSError as e:
        raise InputError(f"cannot be read ({e.strerror})") from e
    except ValueError as e:
        raise InputError(f"is not valid JSON ({e})") from e


def read_curves(doc):
    """[(name, {cmc, fmr, fnmr, eer, eer_threshold, lo, hi, genuine, impostor})] in file order."""
    matchers = field(doc, "matchers", "the document")
    if not isinstance(matchers, dict) or not matchers:
        raise InputError("'matchers' is empty or not an object: nothing to plot")
    out = []
    for name, m in matchers.items():
        w = f"matcher '{name}'"
        roc = field(m, "roc", w)
        hist = field(m, "hist", w)
        c = {
            "cmc": numbers(field(m, "cmc", w), f"{w} cmc"),
            "fmr": numbers(field(roc, "fmr", f"{w} roc"), f"{w} roc.fmr"),
            "fnmr": numbers(field(roc, "fnmr", f"{w} roc"), f"{w} roc.fnmr"),
            "eer": number(field(m, "eer", w), f"{w} eer"),
            "eer_threshold": number(m.get("eer_threshold"), f"{w} eer_threshold"),
            "lo": number(field(hist, "lo", f"{w} hist"), f"{w} hist.lo"),
            "hi": number(field(hist, "hi", f"{w} hist"), f"{w} hist.hi"),
            "genuine": numbers(field(hist, "genuine", f"{w} hist"), f"{w} hist.genuine"),
            "impostor": numbers(field(hist, "impostor", f"{w} hist"), f"{w} hist.impostor"),
        }
        if len(c["fmr"]) != len(c["fnmr"]):
            raise InputError(f"{w}: roc.fmr and roc.fnmr differ in length")
        if len(c["genuine"]) != len(c["impostor"]):
            raise InputError(f"{w}: hist.genuine and hist.impostor differ in length")
        out.append((name, c))
    return out


def title_of(doc, what):
    title = doc.get("title") if isinstance(doc, dict) else None
    return f"{what}: {title}" if title else what


def plot_cmc(doc, curves, out_dir, written):
    fig, ax = pyplot().subplots(figsize=FIGSIZE)
    max_rank = 0
    for name, c in curves:
        cmc = c["cmc"][:10]
        if not cmc:
            continue
        ranks = list(range(1, len(cmc) + 1))
        max_rank = max(max_rank, len(cmc))
        ax.plot(ranks, [100.0 * v for v in cmc], marker="o", label=f"{name} (rank-1 "
                f"{percent(cmc[0])})")
    ax.set_xticks(list(range(1, max(max_rank, 1) + 1)))
    ax.set_ylim(min(ax.get_ylim()[0], 100.0), 100.5)
    ax.set_xlabel("rank")
    ax.set_ylabel("identification rate (%)")
    ax.set_title(title_of(doc, "CMC"))
    ax.grid(True, alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="lower right")
    save(fig, out_dir, "cmc.png", written)


def plot_roc(doc, curves, out_dir, written):
    fig, ax = pyplot().subplots(figsize=FIGSIZE)
    for name, c in curves:
        # FMR = 0 has no place on a log axis; those points lie left of the smallest impostor share.
        pts = [(x, 100.0 * (1.0 - y)) for x, y in zip(c["fmr"], c["fnmr"]) if x > 0]
        if pts:
            ax.plot([p[0] for p in pts], [p[1] for p in pts], label=name)
    ax.set_xscale("log")
    ax.set_xlim(right=1.0)
    for fmr in (0.001, 0.01):
        ax.axvline(fmr, color="grey", linestyle=":", linewidth=0.8)
    ax.set_xlabel("false match rate FMR (share, log scale)")
    ax.set_ylabel("true accept rate TAR = 1 - FNMR (%)")
    ax.set_title(title_of(doc, "ROC"))
    ax.grid(True, which="both", alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="lower right")
    save(fig, out_dir, "roc.png", written)


def plot_det(doc, curves, out_dir, written):
    fig, ax = pyplot().subplots(figsize=FIGSIZE)
    lo, hi = probit(DET_LIMITS[0]), probit(DET_LIMITS[1])
    ax.plot([lo, hi], [lo, hi], color="grey", linestyle="--", linewidth=0.8, label="FMR = FNMR")
    for name, c in curves:
        if not c["fmr"]:
            continue
        has_eer = math.isfinite(c["eer"])
        label = f"{name} (EER {percent(c['eer'])})" if has_eer else name
        line, = ax.plot([probit(x) for x in c["fmr"]], [probit(y) for y in c["fnmr"]], label=label)
        if has_eer:  # on the diagonal: the EER is where FMR = FNMR
            e = probit(c["eer"])
            ax.plot([e], [e], marker="o", color=line.get_color(), linestyle="none")
    ticks = [probit(t) for t in DET_TICKS]
    labels = [f"{100.0 * t:g}" for t in DET_TICKS]
    ax.set_xticks(ticks)
    ax.set_xticklabels(labels)
    ax.set_yticks(ticks)
    ax.set_yticklabels(labels)
    ax.set_xlim(lo, hi)
    ax.set_ylim(lo, hi)
    ax.set_xlabel("false match rate FMR (%, normal deviate scale)")
    ax.set_ylabel("false non-match rate FNMR (%, normal deviate scale)")
    ax.set_title(title_of(doc, "DET"))
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower left", fontsize="small")  # DET curves leave that corner empty
    save(fig, out_dir, "det.png", written)


def plot_histograms(doc, curves, out_dir, written):
    taken = set()
    for name, c in curves:
        bins = len(c["genuine"])
        lo, hi = c["lo"], c["hi"]
        fig, ax = pyplot().subplots(figsize=FIGSIZE)
        if bins and math.isfinite(lo) and math.isfinite(hi):
            if hi <= lo:  # every score equal: one bin of unit width around it
                lo, hi = lo - 0.5, lo + 0.5
            width = (hi - lo) / bins
            edges = [lo + i * width for i in range(bins + 1)]
            centres = [lo + (i + 0.5) * width for i in range(bins)]
            for key, colour, label in (("impostor", "tab:red", "impostor"),
                                       ("genuine", "tab:green", "genuine")):
                counts = c[key]
                total = sum(v for v in counts if math.isfinite(v))
                if total <= 0:
                    continue
                density = [(v if math.isfinite(v) else 0.0) / (total * width) for v in counts]
                ax.hist(centres, bins=edges, weights=density, histtype="stepfilled", alpha=0.35,
                        color=colour, label=f"{label} ({int(total)} pairs)")
                ax.hist(centres, bins=edges, weights=density, histtype="step", color=colour)
        if math.isfinite(c["eer_threshold"]):
            ax.axvline(c["eer_threshold"], color="black", linestyle="--", linewidth=1.0,
                       label=f"EER threshold {c['eer_threshold']:.4g} (EER {percent(c['eer'])})"
                       if math.isfinite(c["eer"]) else f"EER threshold {c['eer_threshold']:.4g}")
        ax.set_xlabel("similarity score (higher = more alike)")
        ax.set_ylabel("density (1 / score unit)")
        ax.set_title(title_of(doc, f"Scores, {name}"))
        ax.grid(True, alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(loc="upper left", fontsize="small")
        save(fig, out_dir, f"hist_{safe_name(name, taken)}.png", written)


def plot_curves(path):
    doc = load(path)
    curves = read_curves(doc)
    out_dir = os.path.dirname(path)
    written = []
    plot_cmc(doc, curves, out_dir, written)
    plot_roc(doc, curves, out_dir, written)
    plot_det(doc, curves, out_dir, written)
    plot_histograms(doc, curves, out_dir, written)
    return written


def plot_scale(path):
    doc = load(path)
    sizes = numbers(field(doc, "sizes", "the document"), "sizes")
    matchers = field(doc, "matchers", "the document")
    if not sizes or not isinstance(matchers, dict) or not matchers:
        raise InputError("'sizes' or 'matchers' is empty: nothing to plot")
    if any(not (s > 0) for s in sizes):
        raise InputError("'sizes' must be positive gallery sizes (log axis)")
    fig, (top, bottom) = pyplot().subplots(2, 1, sharex=True, figsize=FIGSIZE)
    from matplotlib.ticker import NullFormatter  # after pyplot(): the backend is set
    any_time = False
    for name, m in matchers.items():
        w = f"matcher '{name}'"
        rank1 = numbers(field(m, "rank1", w), f"{w} rank1")
        ms = numbers(field(m, "ms_per_probe", w), f"{w} ms_per_probe")
        if len(rank1) != len(sizes) or len(ms) != len(sizes):
            raise InputError(f"{w}: rank1 and ms_per_probe need one value per size")
        top.plot(sizes, [100.0 * v for v in rank1], marker="o", label=name)
        bottom.plot(sizes, ms, marker="s", label=name)
        any_time = any_time or any(math.isfinite(v) and v > 0 for v in ms)
    top.set_xscale("log")
    bottom.set_xticks(sizes)  # the measured sizes, e.g. 61, 1,000, 10,000
    bottom.set_xticklabels([f"{int(s):,}" for s in sizes])
    bottom.xaxis.set_minor_formatter(NullFormatter())
    top.set_ylabel("rank-1 (%)")
    top.set_title(title_of(doc, "Rank-1 and time against gallery size"))
    top.grid(True, which="both", alpha=0.3)
    top.legend(loc="lower left", fontsize="small")
    if any_time:
        bottom.set_yscale("log")
    bottom.set_xlabel("gallery size (identities, log scale)")
    bottom.set_ylabel("time per probe (ms, log)" if any_time else "time per probe (ms)")
    bottom.grid(True, which="both", alpha=0.3)
    written = []
    save(fig, os.path.dirname(path), "scale.png", written)
    return written


def main(argv):
    usage = "usage: plot_eval.py curves.json | plot_eval.py --scale scale.json"
    if len(argv) == 1 and not argv[0].startswith("-"):
        mode, path = plot_curves, argv[0]
    elif len(argv) == 2 and argv[0] == "--scale":
        mode, path = plot_scale, argv[1]
    else:
        print(usage, file=sys.stderr)
        return 2
    try:
        for name in mode(path):
            print(name)
    except InputError as e:
        print(f"plot_eval.py: {path}: {e}", file=sys.stderr)
        return 2
    except ImportError as e:
        print(f"plot_eval.py: {e} (apt-get install python3-matplotlib)", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
