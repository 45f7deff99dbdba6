#!/usr/bin/env python3
"""Fits t = c * kf^p to criterion's estimates of the `growth` group and
prints the median time per kf with the exponent p of each series."""
import json
import math
import pathlib
import sys

root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "target/criterion") / "growth"
for series in ("cold_plan", "one_lp"):
    points = []
    for d in sorted((root / series).glob("*")):
        est = d / "new" / "estimates.json"
        if d.name.isdigit() and est.exists():
            median = json.loads(est.read_text())["median"]["point_estimate"] * 1e-9
            points.append((int(d.name), median))
    points.sort()
    if len(points) < 2:
        print(f"{series}: no data under {root}")
        continue
    xs = [math.log(k) for k, _ in points]
    ys = [math.log(t) for _, t in points]
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    p = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)
    table = ", ".join(f"kf={k}: {t * 1e3:.2f} ms" for k, t in points)
    print(f"{series}: exponent {p:.3f}  ({table})")
