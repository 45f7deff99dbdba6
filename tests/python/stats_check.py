"""scipy's answers for tests/it/stats_scipy.rs: reads a JSON list of
problems on stdin, writes a JSON list of answers on stdout.

Each problem is {"kind": ..., ...}:
- "wilcoxon": d -> {"statistic", "p"} of scipy.stats.wilcoxon(d)
- "mannwhitneyu": x, y -> {"statistic", "p"} of scipy.stats.mannwhitneyu(x, y)
- "binomtest": k, n -> {"p"} of scipy.stats.binomtest(k, n) (p = 1/2)
- "fisher": table -> {"p"} of scipy.stats.fisher_exact(table)
- "wilson": k, n, alpha -> {"lo", "hi"} of binomtest(k, n).proportion_ci
- "exact": k, n, alpha -> {"lo", "hi"} of the same, method="exact"
  (Clopper-Pearson)
- "weighted": y, alpha, defensive -> {"mean", "lo", "hi", "n_eff"}: an
  importance-sampling mean of y with the beta (Clopper-Pearson) interval
  of its effective counts, computed here with numpy and scipy.stats.beta
- "wilcoxon_at": d, thetas -> {"p": [...]}, wilcoxon(d - theta) per theta
- "mannwhitneyu_at": x, y, thetas -> {"p": [...]}, mannwhitneyu(y - theta, x)
- "holm": p -> {"p": [...]}, Holm's adjustment computed here
"""
import json
import sys

import numpy as np
from scipy import stats


def weighted(y, alpha, defensive):
    n = len(y)
    mean = float(y.mean())
    if mean == 0.0:
        upper = stats.beta.ppf(1 - alpha / 2, 1, n) / defensive
        return {"mean": 0.0, "lo": 0.0, "hi": float(min(upper, 1.0)), "n_eff": 0.0}
    var = float(y.var(ddof=1)) / n
    p = min(mean, 1.0)
    n_eff = p * (1 - p) / var if var > 0 else float(n)
    k = p * n_eff
    lo = 0.0 if k == 0 else float(stats.beta.ppf(alpha / 2, k, n_eff - k + 1))
    hi = 1.0 if k == n_eff else float(stats.beta.ppf(1 - alpha / 2, k + 1, n_eff - k))
    return {"mean": mean, "lo": lo, "hi": hi, "n_eff": n_eff}


def holm(p):
    p = np.asarray(p, dtype=float)
    m = len(p)
    order = np.argsort(p, kind="stable")
    out = np.empty(m)
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (m - rank) * p[i]))
        out[i] = running
    return out.tolist()


def answer(q):
    kind = q["kind"]
    if kind == "wilcoxon":
        r = stats.wilcoxon(np.asarray(q["d"]))
        return {"statistic": float(r.statistic), "p": float(r.pvalue)}
    if kind == "mannwhitneyu":
        r = stats.mannwhitneyu(np.asarray(q["x"]), np.asarray(q["y"]))
        return {"statistic": float(r.statistic), "p": float(r.pvalue)}
    if kind == "binomtest":
        return {"p": float(stats.binomtest(q["k"], q["n"]).pvalue)}
    if kind == "fisher":
        return {"p": float(stats.fisher_exact(q["table"]).pvalue)}
    if kind == "wilson":
        ci = stats.binomtest(q["k"], q["n"]).proportion_ci(
            confidence_level=1 - q["alpha"], method="wilson")
        return {"lo": float(ci.low), "hi": float(ci.high)}
    if kind == "exact":
        ci = stats.binomtest(q["k"], q["n"]).proportion_ci(
            confidence_level=1 - q["alpha"], method="exact")
        return {"lo": float(ci.low), "hi": float(ci.high)}
    if kind == "weighted":
        return weighted(np.asarray(q["y"], dtype=float), q["alpha"], q["defensive"])
    if kind == "wilcoxon_at":
        d = np.asarray(q["d"])
        return {"p": [float(stats.wilcoxon(d - t).pvalue) for t in q["thetas"]]}
    if kind == "mannwhitneyu_at":
        x, y = np.asarray(q["x"]), np.asarray(q["y"])
        return {"p": [float(stats.mannwhitneyu(y - t, x).pvalue) for t in q["thetas"]]}
    if kind == "holm":
        return {"p": holm(q["p"])}
    raise ValueError(kind)


json.dump([answer(q) for q in json.load(sys.stdin)], sys.stdout)
