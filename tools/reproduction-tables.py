#!/usr/bin/env python3
"""Prints the side-by-side tables of docs/paper-reproduction.md from `unjam report`'s report.csv.

    python3 tools/reproduction-tables.py results/paper/report/report.csv

The page embeds the output between the markers `<!-- tables:begin -->` and
`<!-- tables:end -->`, and the table of φ after t_c (the fit with a relaxation after the kink)
between `<!-- relaxation:begin -->` and `<!-- relaxation:end -->`;
`--write docs/paper-reproduction.md` replaces both blocks in place.
Every number is copied as report.csv writes it (four significant figures), never recomputed.
"""
import csv
import sys
from collections import defaultdict


def load(path):
    rows = defaultdict(dict)
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            rows[(r["section"], r["quantity"])][r["mu"]] = r
    return rows


def val(rows, section, quantity, mu, field="ours"):
    r = rows.get((section, quantity), {}).get(mu)
    if r is None:
        return "–"
    v = r[field]
    if field == "ours" and r["n"] not in ("", "1") and r["spread"] not in ("", "0", "–"):
        v = f"{v} ± {r['spread']}"
    return v


def tables(rows, mus):
    seeds = {mu: rows[("paper", "t_c (Table 1)")][mu]["n"] for mu in mus}
    P = "paper"
    out = []
    out.append("| μ_p | seeds | H0 (d) | φ0: ours / paper | t_c: ours / paper (Table 1) | "
               "φ_c: ours / paper's fit | Z_c (Z_c w/o rattlers / Song's line) | "
               "ζ_c: ours / paper's fit | c: t* = 0 → after t_c | G^ζ: t* = 0 → G^ζ_c | "
               "G^F_c (paper 0.284) | late z_cm slope (paper −0.011; predicted) |")
    out.append("|" + "---|" * 12)
    phi0 = "φ0 of the φ(t) fit (paper: implied φ_c/(1 − α t_c))"
    zeta = "ζ_c (paper: its fit p0/(μ + q0))"
    song = "Z_c without rattlers (paper: on Song's line Z = 2√3 φ_c/(1 − φ_c))"
    for mu in mus:
        v = lambda q, f="ours": val(rows, P, q, mu, f)
        out.append(
            f"| {mu} | {seeds[mu]} | {v('H0 (d)')} | {v(phi0)} / {v(phi0, 'paper')} | "
            f"{v('t_c (Table 1)')} / {v('t_c (Table 1)', 'paper')} | "
            f"{v('φ_c (paper: its rational fit)')} / {v('φ_c (paper: its rational fit)', 'paper')} | "
            f"{v('Z_c (paper: decreases with μ_p)')} ({v(song)} / {v(song, 'paper')}) | "
            f"{v(zeta)} / {v(zeta, 'paper')} | "
            f"{v('tail exponent c at t* = 0')} → {v('tail exponent c after t_c (paper: 0.8 ± 0.1)')} | "
            f"{v('G^ζ at t* = 0')} → {v('G^ζ_c (paper: higher for larger μ_p)')} | "
            f"{v('G^F_c (paper: 0.284 for all μ_p)')} | "
            f"{v('late z_cm slope (d per t*)')} ({v('late z_cm slope predicted −z_cm⁰ N_e/(N0 Δt_e)')}) |"
        )
    out.append("")
    out.append("Fits over μ_p, to our per-μ_p means (with as many μ_p values as parameters a fit is "
               "exact and its R² says nothing, so the degrees of freedom are given):")
    out.append("")
    out.append("| fit | parameter | ours | paper |")
    out.append("|---|---|---|---|")
    for (section, q), by_mu in rows.items():
        if section == P and "all" in by_mu and "(μ_p) =" in q:
            fit, param = q.split(": ", 1)
            r = by_mu["all"]
            if r["ours"] in ("–", "NaN"):
                continue  # not measured by these runs (a column older runs lack)
            out.append(f"| {fit} | {param} | {r['ours']} | {r['paper']} |")
    out.append("")
    out.append("The first regime and the chain statistics:")
    out.append("")
    out.append("| μ_p | α fit | α line t* < 60 | α predicted | N_K first 20 t* → after t_c | "
               "chains t* = 0 → after t_c | ⟨F⟩* t* = 0 → after t_c | λ of P(L) | ζ > 1 |")
    out.append("|" + "---|" * 9)
    for mu in mus:
        v = lambda q: val(rows, P, q, mu)
        out.append(
            f"| {mu} | {v('α (per t*)')} | {v('α of a straight line for t* < 60')} | "
            f"{v('α predicted from the protocol, N_e/(N_below Δt_e)')} | "
            f"{v('N_K, first 20 t*')} → {v('N_K after t_c')} | "
            f"{v('force chains at t* = 0')} → {v('force chains after t_c')} | "
            f"{v('⟨F⟩* at t* = 0')} → {v('⟨F⟩* after t_c')} | "
            f"{v('λ of P(L) ∝ exp(−L/λ)')} | {v('contacts with ζ > 1')} |"
        )
    out.append("")
    out.extend(agreement(rows, mus))
    return "\n".join(out)


# The paper's numbers counted against ours: (report quantity, tolerance). The paper gives a
# scatter only for the tail exponent (0.8 ± 0.1); elsewhere a number agrees when it lies within
# 2 % of the paper's.
COUNTED = [
    ("H0 (d)", "2 %"),
    ("φ0 of the φ(t) fit (paper: implied φ_c/(1 − α t_c))", "2 %"),
    ("α (per t*)", "2 %"),
    ("t_c (Table 1)", "2 %"),
    ("φ_c (paper: its rational fit)", "2 %"),
    ("Z_c without rattlers (paper: on Song's line Z = 2√3 φ_c/(1 − φ_c))", "2 %"),
    ("ζ_c (paper: its fit p0/(μ + q0))", "2 %"),
    ("G^F_c (paper: 0.284 for all μ_p)", "2 %"),
    ("tail exponent c after t_c (paper: 0.8 ± 0.1)", "± 0.1"),
    ("late z_cm slope (d per t*)", "2 %"),
]


def number(text):
    try:
        x = float(text)
    except (TypeError, ValueError):
        return None
    return x if x == x else None  # NaN: not measured


def within(ours, paper, tolerance):
    if tolerance == "± 0.1":
        return abs(ours - paper) <= 0.1
    return abs(ours - paper) <= 0.02 * abs(paper)


def agreement(rows, mus):
    """How many of the paper's numbers ours reproduce, and Table 1's t_c within the seed
    scatter plus 3 %."""
    out = ["How many of the paper's numbers ours reproduce (the paper's own scatter where it "
           "gives one, else within 2 % of its value; our per-μ_p mean over the seeds):",
           "",
           "| quantity | tolerance | within | μ_p outside |",
           "|---|---|---|---|"]
    total, hits = 0, 0
    for q, tol in COUNTED:
        n, k, outside = 0, 0, []
        for mu in mus:
            r = rows.get(("paper", q), {}).get(mu)
            if r is None:
                continue
            ours, paper = number(r["ours"]), number(r["paper"])
            if ours is None or paper is None:
                continue
            n += 1
            if within(ours, paper, tol):
                k += 1
            else:
                outside.append(mu)
        if n:
            label = q.split(" (paper")[0]
            out.append(f"| {label} | {tol} | {k} of {n} | {', '.join(outside) or '–'} |")
            total, hits = total + n, hits + k
    out.append("")
    out.append(f"In all, {hits} of {total} numbers lie within the tolerance.")
    tc = rows.get(("paper", "t_c (Table 1)"), {})
    ok, n, worst = 0, 0, []
    for mu in mus:
        r = tc.get(mu)
        if r is None:
            continue
        ours, paper = number(r["ours"]), number(r["paper"])
        spread = number(r["spread"]) or 0.0
        if ours is None or paper is None:
            continue
        n += 1
        if abs(ours - paper) <= spread + 0.03 * paper:
            ok += 1
        else:
            worst.append(f"{mu} ({(ours - paper) / paper:+.1%})")
    out.append(f"Table 1's t_c lies within our seed scatter plus 3 % at {ok} of {n} μ_p"
               + (f"; outside: {', '.join(worst)}." if worst else "."))
    return out


def relaxation(rows, mus):
    """φ after t_c: the kink and the rise of the fit with a relaxation, beside the paper's
    φ_c fit and our flat plateau."""
    P = "paper"
    kink = "φ_k at the kink of the fit with a relaxation after t_c (paper: its φ_c fit)"
    rise = "Δ: the change of φ from the kink to the end (paper: a plateau, Δ = 0)"
    end = "φ_k + Δ: φ of that fit at the end (paper: its φ_c fit)"
    flat = "φ_c (paper: its rational fit)"
    out = ["| μ_p | t_k (t*) | φ_k (the minimum) | the paper's φ_c fit | φ_k − the paper's | "
           "Δ, to the end of the run | φ_k + Δ | the flat plateau's φ_c |",
           "|" + "---|" * 8]
    for mu in mus:
        v = lambda q, f="ours", s=P: val(rows, s, q, mu, f)
        out.append(
            f"| {mu} | {v('t_k: the kink of the fit with a relaxation', s='per_mu')} | {v(kink)} | "
            f"{v(kink, 'paper')} | {v(kink, 'difference')} | {v(rise)} | {v(end)} | {v(flat)} |"
        )
    return "\n".join(out)


def replace_block(page, tag, text):
    begin, end = f"<!-- {tag}:begin -->", f"<!-- {tag}:end -->"
    a, b = page.index(begin) + len(begin), page.index(end)
    return page[:a] + "\n" + text + "\n" + page[b:]


def main():
    args = sys.argv[1:]
    if not args:
        sys.exit(__doc__)
    rows = load(args[0])
    mus = sorted({mu for q in rows.values() for mu in q if mu != "all"}, key=float)
    text, phi = tables(rows, mus), relaxation(rows, mus)
    if len(args) == 3 and args[1] == "--write":
        page = replace_block(open(args[2]).read(), "tables", text)
        if "<!-- relaxation:begin -->" in page:
            page = replace_block(page, "relaxation", phi)
        open(args[2], "w").write(page)
    else:
        print(text + "\n\n" + phi)


if __name__ == "__main__":
    main()
