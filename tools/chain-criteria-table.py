#!/usr/bin/env python3
"""Summarises examples/chain_criteria's CSV (paper against Peters et al. chains, per snapshot)
as the table of docs/paper-reproduction.md: the values at t* = 0 and the mean over the
snapshots after t_c (t_c from `unjam report`'s report.csv; seeds pooled).

    python3 tools/chain-criteria-table.py results/paper/chain-criteria.csv results/paper/report/report.csv
"""
import collections
import csv
import sys

if len(sys.argv) != 3:
    sys.exit(__doc__)
tc = {}
for r in csv.DictReader(open(sys.argv[2])):
    if r["section"] == "paper" and r["quantity"] == "t_c (Table 1)":
        tc[r["mu"]] = float(r["ours"])
agg = collections.defaultdict(list)
for r in csv.DictReader(open(sys.argv[1])):
    mu, t = f"{float(r['mu']):.2f}", float(r["time_star"])
    if mu not in tc:
        continue
    if t == 0:
        agg[(mu, r["criterion"], "start")].append(r)
    elif t > tc[mu]:
        agg[(mu, r["criterion"], "after")].append(r)


def m(mu, crit, when, field):
    v = [float(r[field]) for r in agg[(mu, crit, when)]]
    return sum(v) / len(v) if v else float("nan")


print("| μ_p | paper: chains t* = 0 → after t_c | paper: G^F | Peters: chains | Peters: G^F | Peters: mean length |")
print("|---|---|---|---|---|---|")
for mu in sorted(tc, key=float):
    cells = [
        f"{m(mu, c, 'start', f):{fmt}} → {m(mu, c, 'after', f):{fmt}}"
        for c, f, fmt in [("paper", "chains", ".0f"), ("paper", "gini_f", ".3f"),
                          ("peters", "chains", ".0f"), ("peters", "gini_f", ".3f"),
                          ("peters", "mean_length", ".2f")]
    ]
    print(f"| {mu} | " + " | ".join(cells) + " |")
