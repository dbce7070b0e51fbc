#!/usr/bin/env python3
"""Per-probe normalisation of open-set decisions, compared on an eval's score file.

  scripts/probe_norm_study.py R/scores_adaptive.bob4

R is an `mpuface eval --non-mated N` output (its bob 4-column scores: claimed subject, real
subject, probe, score). For each probe: the best score of every subject, ranked; the probe is
non-mated when its real subject has no score column. Prints FNIR at FPIR 1 / 5 / 10 % for the
top score and for per-probe normalised forms: the gap to the second, T-norm over all / the next
N subjects (Auckenthaler et al. 2000), a crude W-score (Weibull tail, Scheirer et al. 2011),
blends, and the centred form s1 + a (s1 - mean of the next N) that host/identify/probe_norm.hpp
implements. Thresholds are the lowest that keep FPIR at or under the target, as eval's.
"""
import sys, math, collections, statistics as st
def load(path):
    S = collections.defaultdict(dict)  # probe -> subject -> best score
    real = {}
    for line in open(path):
        c, r, p, s = line.split()
        s = float(s)
        if math.isnan(s): continue
        real[p] = r
        S[p][c] = max(s, S[p].get(c, -1e9))
    return S, real
def rates(S, real, gallery, score_fn, target):
    mated = [p for p in S if real[p] in gallery]
    nm = [p for p in S if real[p] not in gallery]
    def top(p):
        items = sorted(S[p].items(), key=lambda kv: -kv[1])
        return items
    nm_scores = sorted((score_fn(top(p)) for p in nm), reverse=True)
    # lowest threshold with FPIR <= target: ties -> threshold just above the k-th
    k = int(math.floor(target * len(nm)))
    thr = nm_scores[k] + 1e-12 if k < len(nm_scores) else -1e9
    fnir = sum(1 for p in mated if not (top(p)[0][0] == real[p] and score_fn(top(p)) >= thr)) / len(mated)
    return thr, fnir, len(mated), len(nm)
def raw(items): return items[0][1]
def tnorm(n):
    def f(items):
        rest = [s for _, s in items[1:1 + n]] if n else [s for _, s in items[1:]]
        m = st.mean(rest); sd = st.pstdev(rest) or 1e-6
        return (items[0][1] - m) / sd
    return f
def gap(items): return items[0][1] - items[1][1]
def wscore(n):
    # Scheirer et al. 2011: Weibull fit to the tail (top n excluding the top), W = CDF(top-1)
    def f(items):
        tail = [s for _, s in items[1:1 + n]]
        # fit Weibull by method of moments on shifted scores (crude, no scipy)
        lo = min(tail) - 1e-3
        x = [t - lo for t in tail]
        m = st.mean(x); v = st.pvariance(x) or 1e-9
        cv = math.sqrt(v) / m
        k = max(0.3, cv ** -1.086)
        lam = m / math.gamma(1 + 1 / k)
        y = max(items[0][1] - lo, 0)
        return 1 - math.exp(-((y / lam) ** k))
    return f
path = sys.argv[1]
S, real = load(path)
gallery = set()
for p in S:
    gallery |= set(S[p].keys())


def report(label, fn):
    out = []
    for t in (0.01, 0.05, 0.1):
        thr, fnir, m, n = rates(S, real, gallery, fn, t)
        out.append(f"FPIR {t:.2f}: FNIR {100*fnir:5.1f}%")
    print(f"{label:10s} ({m} mated, {n} non-mated)  " + "  ".join(out))


def blend_t(a):
    def f(items):
        rest = [s for _, s in items[1:]]
        m = st.mean(rest); sd = st.pstdev(rest) or 1e-6
        return items[0][1] + a * (items[0][1] - m) / sd * 0.05
    return f


def blend_gap(a):
    return lambda items: items[0][1] + a * (items[0][1] - items[1][1])


def centred(a, n=None):
    """s1 + a (s1 - mean of the next n subjects; all of them when n is None)."""
    def f(items):
        rest = [s for _, s in (items[1:] if n is None else items[1:1 + n])]
        return items[0][1] + a * (items[0][1] - st.mean(rest))
    return f


for name, fn in [("raw", raw), ("gap", gap), ("tnorm-all", tnorm(0)), ("tnorm-10", tnorm(10)),
                 ("tnorm-20", tnorm(20)), ("wscore-10", wscore(10)), ("wscore-20", wscore(20))]:
    report(name, fn)
print("-- blends")
for name, fn in [("raw+0.5t", blend_t(0.5)), ("raw+1t", blend_t(1)), ("raw+2t", blend_t(2)),
                 ("raw+0.5gap", blend_gap(0.5)), ("raw+1gap", blend_gap(1)),
                 ("raw+2gap", blend_gap(2))]:
    report(name, fn)
print("-- centred blends: s1 + a (s1 - mean of the other subjects)")
for a in (0.25, 0.5, 1.0, 2.0):
    report(f"a={a}", centred(a))
print("-- centred a=1 over the top-N others")
for n in (5, 10, 20, 1000):
    report(f"N={n}", centred(1.0, n))
