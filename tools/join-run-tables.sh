#!/bin/bash
# Joins the runs' own study tables of a data set into one table each:
#
#   tools/join-run-tables.sh DIR NAME [NAME...]
#
# For each NAME, DIR/mu*-seed*/NAME.csv (those that exist) become DIR/NAME.csv: the first
# file's header, then every file's rows in the runs' order. A NAME no run has is left alone.
set -euo pipefail
dir=$1
shift
for name in "$@"; do
    files=("$dir"/mu*-seed*/"$name".csv)
    [ -f "${files[0]}" ] || continue
    { head -n 1 "${files[0]}"; for f in "${files[@]}"; do tail -n +2 "$f"; done; } > "$dir/$name.csv"
done
