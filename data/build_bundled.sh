#!/usr/bin/env bash
# Rebuild the bundled surrogate stores of spinmodel/data (run from data/). Each store records
# the command that built it in its `command` attribute.
set -euo pipefail
cd "$(dirname "$0")"
spinmodel grid --sigma 0.2 --omega-step 20 --theta-points 11 -o hy51_sigma0.2_random-theta_20n.nc
spinmodel grid --sigma 0.2 --omega-step 5 --theta-points 41 -o hy51_sigma0.2_random-theta_5n.nc
spinmodel grid --sigma 0.4 --omega-step 20 --theta-points 11 -o hy51_sigma0.4_random-theta_20n.nc
spinmodel grid --sigma 0.4 --omega-step 5 --theta-points 41 -o hy51_sigma0.4_random-theta_5n.nc
spinmodel grid --kind theta-star --sigma 0.2 --omega-min -399.92 --omega-max 1600 \
    --omega-step 0.26 --theta-points 31 -o hy51_sigma0.2_theta-star_0.26n.nc
spinmodel grid --kind symplectic --from hy51_sigma0.2_theta-star_0.26n.nc -o hy51_sigma0.2_symplectic.nc
