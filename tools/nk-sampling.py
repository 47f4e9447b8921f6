#!/usr/bin/env python3
"""N_K (particles with K > m g d / 5) by how it is sampled, from committed series.csv files:
the peak over the 0.1 ms checks of each 1 ms row (what the report plots), the instantaneous
value at each 1 ms row, and the value only at the rows just before each extraction event
(every 0.02 s: what a sampler tied to the extraction would see, protocol §4); and, where the
series record it (`n_k_rotation_peak`), the peak per row with the rotational energy counted
too. Means over the first 20 t* of extraction and after t_c (t_c from `unjam report`'s
report.csv), seeds pooled.

    python3 tools/nk-sampling.py results/paper/report/report.csv results/paper/mu*/series.csv*

(a series.csv.gz, as committed result folders keep it, is read as well)
"""
import collections
import csv
import gzip
import sys

if len(sys.argv) < 3:
    sys.exit(__doc__)
tc = {}
for r in csv.DictReader(open(sys.argv[1])):
    if r["section"] == "paper" and r["quantity"] == "t_c (Table 1)":
        tc[r["mu"]] = float(r["ours"])
acc = collections.defaultdict(list)
for path in sys.argv[2:]:
    f = gzip.open(path, "rt") if path.endswith(".gz") else open(path)
    rows = [r for r in csv.DictReader(f) if r["stage"] == "3"]
    if not rows:
        continue
    mu = path.split("/")[-2].split("-")[0].removeprefix("mu")
    mu = f"{float(mu):.2f}"
    if mu not in tc:
        continue
    t0 = float(rows[0]["time_star"])
    dt_e = 0.02 / 0.0100964  # Δt_e in t*
    for r in rows:
        t = float(r["time_star"]) - t0
        when = "first" if t < 20 else ("after" if t > tc[mu] else None)
        if when is None:
            continue
        acc[(mu, when, "peak")].append(float(r["n_k_peak"]))
        acc[(mu, when, "row")].append(float(r["n_k"]))
        rot = float(r.get("n_k_rotation_peak") or "nan")
        if rot == rot:
            acc[(mu, when, "rotation")].append(rot)
        # The row just before an event: its time is within one row (0.1 t*) below a multiple of Δt_e.
        phase = (t / dt_e) % 1.0
        if phase > 1.0 - 0.0999 / dt_e:
            acc[(mu, when, "event")].append(float(r["n_k"]))


def mean(k):
    v = acc[k]
    return sum(v) / len(v) if v else float("nan")


samplings = ["peak", "row", "event"] + (["rotation"] if any(k[2] == "rotation" for k in acc) else [])
heads = {"peak": "peak per 1 ms row: first 20 t* → after t_c", "row": "instantaneous, every 1 ms",
         "event": "only before each extraction (every 20 ms)",
         "rotation": "peak per 1 ms row, rotation counted too"}
print("| μ_p | " + " | ".join(heads[s] for s in samplings) + " |")
print("|---|" + "---|" * len(samplings))
for mu in sorted({k[0] for k in acc}, key=float):
    cells = [f"{mean((mu, 'first', s)):.3f} → {mean((mu, 'after', s)):.2f}" for s in samplings]
    print(f"| {mu} | " + " | ".join(cells) + " |")
