#!/usr/bin/env python3
"""One column per sensitivity run: the per-μ_p values of `unjam report`'s report.csv for each
run folder's own report (one variant per folder, so nothing is averaged across variants),
with the difference from the first (the baseline) below each value.

    for v in base dt2 ...; do unjam report runs/sens-$v --out runs/sens-$v/report; done
    python3 tools/sensitivity-table.py base=runs/sens-base/report/report.csv dt2=...
"""
import csv
import sys

QUANTITIES = [
    ("H0 (d)", "H0 (d)", ".2f"),
    ("φ0", "φ0 of the φ(t) fit (paper: implied φ_c/(1 − α t_c))", ".4f"),
    ("Z0", "Z0 at t* = 0", ".3f"),
    ("α (per t*)", "α (per t*)", ".3e"),
    ("t_c", "t_c (Table 1)", ".1f"),
    ("φ_c", "φ_c (paper: its rational fit)", ".4f"),
    ("Z_c", "Z_c (plateau after t_c)", ".3f"),
    ("Z_c w/o rattlers", "Z_c without rattlers", ".3f"),
    ("ζ_c (all contacts)", "ζ_c (paper: its fit p0/(μ + q0))", ".4f"),
    ("ζ_c (strong network)", "ζ_c over the strong network f_n > f̄_n (paper: its fit)", ".4f"),
    ("G^ζ_c", "G^ζ_c (paper: higher for larger μ_p)", ".4f"),
    ("G^F_c", "G^F_c (paper: 0.284 for all μ_p)", ".4f"),
    ("c after t_c", "tail exponent c after t_c (paper: 0.8 ± 0.1)", ".3f"),
    ("N_K after t_c", "N_K after t_c", ".2f"),
    ("late z_cm slope", "late z_cm slope (d per t*)", ".5f"),
]


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    variants = []
    for arg in sys.argv[1:]:
        name, path = arg.split("=", 1)
        values = {}
        for r in csv.DictReader(open(path)):
            if r["section"] in ("paper", "per_mu") and r["quantity"] not in values:
                try:
                    values[r["quantity"]] = float(r["ours"])
                except ValueError:
                    pass
        variants.append((name, values))
    print("| quantity | " + " | ".join(n for n, _ in variants) + " |")
    print("|---|" + "---|" * len(variants))
    base = variants[0][1]
    for label, key, fmt in QUANTITIES:
        cells = []
        for k, (_, v) in enumerate(variants):
            x = v.get(key, float("nan"))
            cell = f"{x:{fmt}}"
            if k > 0 and key in base and x == x:
                cell += f" ({x - base[key]:+{fmt}})"
            cells.append(cell)
        print(f"| {label} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
