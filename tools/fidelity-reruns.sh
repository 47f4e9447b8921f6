#!/bin/bash
# The paper page's sensitivity runs at full scale (docs/paper-reproduction.md, *The Δt/2
# run* and *φ after t_c*): μ_p = 0.5 after the frictionless pour, seeds 1–3, each with
#   - the extraction height moving with the column (extract_of_height=current),
#   - the time step halved (dt=5e-6),
#   - the plain protocol, the baseline both are compared with on the same build (on a build
#     whose physics is the data set's it is bit for bit the data set's frictionless seeds,
#     results/paper-frictionless/mu0.5-seed*: skip it then with BASELINE=no).
# Each run is one single-thread process (about 30–40 min at Δt on the 2-core VM of
# benches/README.md, twice that at Δt/2). Resumable: a point whose folder exists is resumed
# from its last checkpoint, so rerunning the script after a kill carries on.
#
#   tools/fidelity-reruns.sh                 # JOBS=1 (default) or JOBS=2
#   unjam report runs/fidelity-dt2 --out runs/fidelity-dt2/report    # then, per folder
set -euo pipefail
export MUS=0.5 SEEDS=${SEEDS:-"1 2 3"} JOBS=${JOBS:-1}
ROOT=runs/fidelity-current tools/sweep-local.sh --set prep_friction=0 --set extract_of_height=current
if [ "${BASELINE:-yes}" != no ]; then
    ROOT=runs/fidelity-dt tools/sweep-local.sh --set prep_friction=0
fi
ROOT=runs/fidelity-dt2 tools/sweep-local.sh --set prep_friction=0 --set dt=5e-6
