#!/usr/bin/env python3
"""Summarises the per-snapshot CSVs of the examples as the tables of docs/paper-reproduction.md:
the value at t* = 0 and the mean over the snapshots after t_c (t_c from `unjam report`'s
report.csv; seeds pooled).

    python3 tools/snapshot-tables.py chains results/paper/chain-criteria.csv results/paper/report/report.csv
    python3 tools/snapshot-tables.py conventions results/paper/snapshot-conventions.csv results/paper/report/report.csv
    python3 tools/snapshot-tables.py gap results/paper/coordination-gap.csv results/paper/report/report.csv

`chains`: examples/chain_criteria (the paper's chain rule against Peters et al.'s, and the
paper's rule inside the φ cuboid only), then G^F_c under each reading of the paper's
f̄ and chain intensity that the rows hold (f̄ per particle, mean force magnitude, total f_n).
`conventions`: examples/snapshot_conventions. First ⟨ζ⟩ averaged over all contacts, the strong
network, force weighted, ..., each column beside the paper's fit ζ_c = p0/(μ_p + q0), with our
own fit of that form per column and its largest distance from the paper's fit. Then Z over the
column and in the φ cuboid (with and without rattlers) beside Song et al.'s line at our φ_c.
`gap`: examples/coordination_gap. Z in the φ cuboid counting every neighbour closer than a
surface gap g (g = 0: the contacts that carry force), beside Song et al.'s line at our φ_c.
"""
import collections
import csv
import sys

if len(sys.argv) != 4 or sys.argv[1] not in ("chains", "conventions", "gap"):
    sys.exit(__doc__)
kind, rows_csv, report_csv = sys.argv[1:]
tc, phi_c = {}, {}
for r in csv.DictReader(open(report_csv)):
    if r["section"] == "paper" and r["quantity"] == "t_c (Table 1)":
        tc[r["mu"]] = float(r["ours"])
    if r["section"] == "paper" and r["quantity"].startswith("φ_c (paper"):
        phi_c[r["mu"]] = float(r["ours"])
agg = collections.defaultdict(list)
for r in csv.DictReader(open(rows_csv)):
    mu, t = f"{float(r['mu']):.2f}", float(r["time_star"])
    if mu not in tc:
        continue
    key = (mu, r.get("criterion", ""))
    if t == 0:
        agg[key + ("start",)].append(r)
    elif t > tc[mu]:
        agg[key + ("after",)].append(r)


def m(mu, crit, when, field):
    v = [float(r[field]) for r in agg[(mu, crit, when)]]
    return sum(v) / len(v) if v else float("nan")


mus = sorted(tc, key=float)
if kind == "chains":
    print("| μ_p | paper: chains t* = 0 → after t_c | paper: G^F | Peters: chains | Peters: G^F | Peters: mean length | paper's rule in the φ cuboid: chains | in the cuboid: G^F |")
    print("|---|---|---|---|---|---|---|---|")
    for mu in mus:
        cells = [
            f"{m(mu, c, 'start', f):{fmt}} → {m(mu, c, 'after', f):{fmt}}"
            for c, f, fmt in [("paper", "chains", ".0f"), ("paper", "gini_f", ".3f"),
                              ("peters", "chains", ".0f"), ("peters", "gini_f", ".3f"),
                              ("peters", "mean_length", ".2f"),
                              ("paper_cuboid", "chains", ".0f"), ("paper_cuboid", "gini_f", ".3f")]
        ]
        print(f"| {mu} | " + " | ".join(cells) + " |")
    # G^F_c by other readings of the paper's threshold f̄ and of a chain's intensity, where the rows have them
    # (runs studied before a reading was added lack its rows).
    readings = [("paper", "the paper's rule as ours"),
                ("paper_particle_mean", "f̄ as the mean over particles of their mean f_n"),
                ("paper_0.9mean", "f̄ 10 % below the contact mean"),
                ("paper_1.1mean", "f̄ 10 % above it"),
                ("paper_magnitude", "intensity as the mean force magnitude (f_n² + f_t²)^½"),
                ("paper_total", "intensity as the total f_n along the chain")]
    readings = [r for r in readings if any(k[1] == r[0] for k in agg)]
    if len(readings) > 1:
        print()
        print("| μ_p | " + " | ".join(f"G^F_c: {h}" for _, h in readings) + " |")
        print("|---|" + "---|" * len(readings))
        for mu in mus:
            print(f"| {mu} | " + " | ".join(f"{m(mu, c, 'after', 'gini_f'):.3f}" for c, _ in readings)
                  + " |")
    sys.exit()


def fit(xs, ys):
    """Least squares ζ = p0/(μ + q0) by Gauss-Newton from the linearised 1/ζ = (μ + q0)/p0."""
    n = len(xs)
    inv = [1 / y for y in ys]
    sx, sy = sum(xs), sum(inv)
    sxx, sxy = sum(x * x for x in xs), sum(x * v for x, v in zip(xs, inv))
    slope = (n * sxy - sx * sy) / (n * sxx - sx * sx)
    p0 = 1 / slope
    q0 = (sy - slope * sx) / n * p0
    for _ in range(50):
        # Residuals r = y − p0/(x + q0); Jacobian columns ∂/∂p0 = 1/(x+q0), ∂/∂q0 = −p0/(x+q0)².
        a = [1 / (x + q0) for x in xs]
        b = [-p0 / (x + q0) ** 2 for x in xs]
        r = [y - p0 / (x + q0) for x, y in zip(xs, ys)]
        aa, ab, bb = sum(u * u for u in a), sum(u * v for u, v in zip(a, b)), sum(v * v for v in b)
        ar, br = sum(u * v for u, v in zip(a, r)), sum(u * v for u, v in zip(b, r))
        det = aa * bb - ab * ab
        p0 += (bb * ar - ab * br) / det
        q0 += (aa * br - ab * ar) / det
    return p0, q0


if kind == "gap":
    gaps = [c for c in next(csv.reader(open(rows_csv))) if c.startswith("z_gap_")]
    print("| μ_p | φ_c | Song's line 2√3 φ_c/(1 − φ_c) | "
          + " | ".join("Z of the touching pairs (gap < 0)" if float(c[len("z_gap_"):]) == 0
                       else f"Z with gap < {c[len('z_gap_'):]} d" for c in gaps) + " |")
    print("|---|---|---|" + "---|" * len(gaps))
    for mu in mus:
        f = phi_c[mu]
        print(f"| {mu} | {f:.4f} | {2 * 3 ** 0.5 * f / (1 - f):.3f} | "
              + " | ".join(f"{m(mu, '', 'after', c):.3f}" for c in gaps) + " |")
    sys.exit()

cols = ["all", "strong", "weak", "force_weighted", "cuboid", "not_sliding", "median"]
paper = {mu: 0.4747 / (float(mu) + 0.4417) for mu in mus}
after = {(mu, c): m(mu, "", "after", c) for mu in mus for c in cols}
print("| μ_p | paper's fit | " + " | ".join(cols) + " |")
print("|---|---|" + "---|" * len(cols))
for mu in mus:
    print(f"| {mu} | {paper[mu]:.3f} | " + " | ".join(f"{after[(mu, c)]:.3f}" for c in cols) + " |")
fits = [fit([float(mu) for mu in mus], [after[(mu, c)] for mu in mus]) for c in cols]
print("| p0 (paper 0.4747) | | " + " | ".join(f"{p:.4f}" for p, _ in fits) + " |")
print("| q0 (paper 0.4417) | | " + " | ".join(f"{q:.4f}" for _, q in fits) + " |")
print("| largest distance from the paper's fit | | "
      + " | ".join(f"{max(abs(after[(mu, c)] - paper[mu]) for mu in mus):.3f}" for c in cols) + " |")
print()
zc = ["z_column", "z_cuboid", "z_cuboid_no_rattlers"]
print("| μ_p | φ_c | Song's line 2√3 φ_c/(1 − φ_c) | " + " | ".join(zc) + " |")
print("|---|---|---|" + "---|" * len(zc))
for mu in mus:
    f = phi_c[mu]
    print(f"| {mu} | {f:.4f} | {2 * 3 ** 0.5 * f / (1 - f):.3f} | "
          + " | ".join(f"{m(mu, '', 'after', c):.3f}" for c in zc) + " |")
