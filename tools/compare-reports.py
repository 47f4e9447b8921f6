#!/usr/bin/env python3
"""Two sets of runs side by side, from their `unjam report` tables: per μ_p and quantity, the
mean ± sample standard deviation (seeds) of each set, the difference, and whether the
difference lies within the seed scatter: |Δ| ≤ 2 √(s_a²/n_a + s_b²/n_b), about 95 % for
normal scatter (with one run in a set, its own s counts as the other set's).

    unjam report results/paper/mu0.5-seed1 ... --out /tmp/old
    unjam report runs/new --out /tmp/new
    python3 tools/compare-reports.py committed=/tmp/old/report.csv new=/tmp/new/report.csv

Writes a Markdown table to stdout.
"""
import csv
import math
import sys

from importlib.machinery import SourceFileLoader
from pathlib import Path

QUANTITIES = SourceFileLoader(
    "sensitivity_table", str(Path(__file__).with_name("sensitivity-table.py"))
).load_module().QUANTITIES + [
    ("φ_k (kink of the relaxation fit)", "φ_k at the kink of the fit with a relaxation after t_c (paper: its φ_c fit)", ".4f"),
    ("Δ (change of φ from the kink to the end)", "Δ: the change of φ from the kink to the end (paper: a plateau, Δ = 0)", ".4f"),
    ("φ_k + Δ (φ at the end)", "φ_k + Δ: φ of that fit at the end (paper: its φ_c fit)", ".4f"),
]


def load(path):
    out = {}
    with open(path) as f:
        for row in csv.DictReader(f):
            if row["section"] not in ("paper", "per_mu"):
                continue
            if (row["quantity"], row["mu"]) in out:
                continue
            try:
                mean, sd, n = float(row["ours"]), float(row["spread"]), int(row["n"])
            except (KeyError, ValueError):
                continue
            out[(row["quantity"], row["mu"])] = (mean, sd, n)
    return out


def main():
    if len(sys.argv) != 3 or any("=" not in a for a in sys.argv[1:]):
        sys.exit(__doc__)
    (na, pa), (nb, pb) = (a.split("=", 1) for a in sys.argv[1:])
    a, b = load(pa), load(pb)
    mus = sorted({mu for (_, mu) in a} & {mu for (_, mu) in b})
    print(f"| quantity | μ_p | {na} | {nb} | difference | within the seed scatter |")
    print("|---|---|---|---|---|---|")
    within = total = 0
    for short, label, fmt in QUANTITIES:
        for mu in mus:
            if (label, mu) not in a or (label, mu) not in b:
                continue
            (ma, sa, ka), (mb, sb, kb) = a[(label, mu)], b[(label, mu)]
            if not (math.isfinite(ma) and math.isfinite(mb)):
                continue
            # A set of one run, or one whose spread the report does not give (0), takes the
            # other set's spread.
            sa2 = sa if ka > 1 and sa > 0 else sb
            sb2 = sb if kb > 1 and sb > 0 else sa
            cell = lambda m, s, k: f"{m:{fmt}} ± {s:{fmt}} ({k})" if k > 1 else f"{m:{fmt}} (1)"
            if sa2 <= 0 and sb2 <= 0:
                verdict = "– (no spread: one run each)"
            else:
                bound = 2 * math.sqrt(sa2**2 / ka + sb2**2 / kb)
                ok = abs(mb - ma) <= bound
                within += ok
                total += 1
                verdict = f"{'yes' if ok else 'no'} (bound {bound:{fmt}})"
            print(f"| {short} | {mu} | {cell(ma, sa, ka)} | {cell(mb, sb, kb)} | "
                  f"{mb - ma:+{fmt}} | {verdict} |")
    if total:
        print(f"\n{within} of {total} differences lie within the seed scatter.")


if __name__ == "__main__":
    main()
