#!/usr/bin/env python3
"""Summarises the two extraction studies of each run as the tables of docs/paper-reproduction.md,
per μ_p with the seeds pooled (mean ± sample standard deviation where there are several):

    python3 tools/extraction-tables.py origin results/paper/removal-origin.csv
    python3 tools/extraction-tables.py profile results/paper/phi-profile.csv results/paper/report/report.csv

`origin`: examples/removal_origin. Per run, how many of the spheres removed per event in the
first regime had their centre inside the φ cuboid (N*_e of N_e), and the paper's own α,
N*_e/(Δt_e N*_0), beside the α of the φ(t) fit.
`profile`: examples/phi_profile (`--slab 5.75`, the cuboid's 2–25 d in four slabs). φ by centre
count in the core (the cuboid's footprint) at the start of extraction, at its lowest snapshot
(every 0.5 s) and at the last snapshot, for the three lower slabs together (inside the
extraction region) and the top slab (19.25–25 d, which straddles H0/2), beside the kink t_k
of the relaxation fit (report.csv); and in the slab above the cuboid (25–30.75 d, never
excavated) at the start and the end.
"""
import collections
import csv
import math
import re
import sys


def mean_sd(v):
    v = [x for x in v if math.isfinite(x)]
    if not v:
        return float("nan"), float("nan"), 0
    m = sum(v) / len(v)
    sd = math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1)) if len(v) > 1 else 0.0
    return m, sd, len(v)


def cell(v, fmt):
    m, sd, n = mean_sd(v)
    if n == 0:
        return "–"
    return f"{m:{fmt}} ± {sd:{fmt}}" if n > 1 else f"{m:{fmt}}"


def signed(v):
    """A cell with the mean's sign: +m ± s."""
    m, sd, n = mean_sd(v)
    if n == 0:
        return "–"
    return f"{m:+.4f} ± {sd:.4f}" if n > 1 else f"{m:+.4f}"


def e4(v):
    """A cell in units of 1e-4: (m ± s)e-4, or me-4 for one value."""
    c = cell([x * 1e4 for x in v], ".2f")
    return f"({c})e-4" if "±" in c else f"{c}e-4"


def mu_of(run):
    g = re.match(r"mu([0-9.]+)-seed", run)
    return f"{float(g.group(1)):.2f}" if g else None


if len(sys.argv) < 3 or sys.argv[1] not in ("origin", "profile"):
    sys.exit(__doc__)
kind = sys.argv[1]

if kind == "origin":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    per = collections.defaultdict(list)
    for r in csv.DictReader(open(sys.argv[2])):
        per[f"{float(r['mu']):.2f}"].append(r)
    print("| μ_p | seeds | removed per event from inside the cuboid (of 30) | fraction | "
          "α* = N*_e/(Δt_e N*_0) | α of the φ(t) fit | fit / α* |")
    print("|---|---|---|---|---|---|---|")
    for mu in sorted(per, key=float):
        rs = per[mu]
        col = lambda k: [float(r[k]) for r in rs]
        ratio = [float(r["alpha_fit"]) / float(r["alpha_cuboid"]) for r in rs]
        print(f"| {mu} | {len(rs)} | {cell(col('n_e_cuboid'), '.1f')} | {cell(col('fraction'), '.3f')} | "
              f"{e4(col('alpha_cuboid'))} | {e4(col('alpha_fit'))} | {cell(ratio, '.3f')} |")
    sys.exit()

if len(sys.argv) != 4:
    sys.exit(__doc__)
t_k = {}
for r in csv.DictReader(open(sys.argv[3])):
    if r["section"] == "per_mu" and r["quantity"].startswith("t_k:"):
        try:
            t_k[r["mu"]] = float(r["ours"])
        except ValueError:
            pass
# (run) -> t* -> slab bottom -> φ, core only.
prof = collections.defaultdict(lambda: collections.defaultdict(dict))
for r in csv.DictReader(open(sys.argv[2])):
    if r["region"] == "core":
        prof[r["run"]][float(r["t_star"])][round(float(r["z_lo_d"]), 2)] = float(r["phi"])
groups = {"lower": [2.0, 7.75, 13.5], "top": [19.25], "above": [25.0]}
per = collections.defaultdict(lambda: collections.defaultdict(list))
for run, by_t in prof.items():
    mu = mu_of(run)
    if mu is None or mu not in t_k:
        continue
    times = [t for t in sorted(by_t) if t >= -1e-6]
    if not times:
        continue
    for g, slabs in groups.items():
        series = []
        for t in times:
            v = [by_t[t][z] for z in slabs if z in by_t[t]]
            if len(v) == len(slabs):
                series.append((t, sum(v) / len(v)))
        if len(series) < 2:
            continue
        low = min(series, key=lambda p: p[1])
        per[mu][(g, "start")].append(series[0][1])
        per[mu][(g, "min")].append(low[1])
        per[mu][(g, "t_min")].append(low[0])
        per[mu][(g, "end")].append(series[-1][1])
        per[mu][(g, "rise")].append(series[-1][1] - low[1])
print("| μ_p | t_k of the φ(t) fit | lower three slabs (2–19.25 d): t* = 0, lowest, end | "
      "their lowest at t* | their rise from the lowest to the end | top slab (19.25–25 d): "
      "t* = 0, lowest, end | its rise | above the cuboid (25–30.75 d): t* = 0, end |")
print("|---|---|---|---|---|---|---|---|")
for mu in sorted(per, key=float):
    d = per[mu]
    m = lambda key: mean_sd(d[key])[0]
    print(f"| {mu} | {t_k[mu]:.0f} | {m(('lower', 'start')):.3f}, {m(('lower', 'min')):.3f}, "
          f"{m(('lower', 'end')):.3f} | {cell(d[('lower', 't_min')], '.0f')} | "
          f"{signed(d[('lower', 'rise')])} | {m(('top', 'start')):.3f}, {m(('top', 'min')):.3f}, "
          f"{m(('top', 'end')):.3f} | {signed(d[('top', 'rise')])} | "
          f"{m(('above', 'start')):.3f}, {m(('above', 'end')):.3f} |")
