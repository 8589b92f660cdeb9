#!/usr/bin/env bash
# Run documented walk commands, scaled down, with the code of CHECKOUT into OUT (issue 13):
#   docs/studies/restructure_walks.sh CHECKOUT OUT
# Every chain has its own stream, so 16 chains x 2e5 orbits are the first 16 chains of the
# documented ensembles, cut at 2e5 orbits. Compare with docs/studies/restructure_compare.py.
set -uo pipefail
src=$1; out=$2; mkdir -p "$out"; cd "$out"
w() { name=$1; shift; PYTHONPATH="$src" python -c "import sys; from spinmodel.cli.main import main; sys.argv=['spinmodel']+sys.argv[1:]; main()" walk "$@" -o "$name.nc" > "$name.txt" 2>&1; echo "$name rc $?" >> log.txt; }
w rt_s02 --chains 16 --orbits 200000 --seed 0
w fast_s04 --method fast --sigma 0.4 --chains 16 --orbits 200000 --seed 3
w ts_s02 --method theta-star --chains 16 --orbits 200000 --seed 0
w sym_s02 --method symplectic --chains 16 --orbits 200000 --seed 0
w ts_fission --method theta-star --chains 8 --orbits 100000 --fission-hours 40 --seed 1
w exact_s02 --method exact --chains 2 --orbits 2000 --seed 0
echo done >> log.txt
