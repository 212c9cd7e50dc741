#!/usr/bin/env bash
# Hashes of the Monte Carlo outputs, for checking that a refactoring leaves them bit-identical:
#   bench/mc_output_hashes.sh BIN_DIR [WORK_DIR]
# BIN_DIR holds `janssen` and `validate_moments`. Each line: a sha256 and the configuration.
# `janssen simulate --json` files are hashed without their "seconds" and "threads" lines, so a run
# on 1 and on 2 threads must give the same hash; validate_moments --quick by its --csv file.
set -euo pipefail
bin=${1:?usage: mc_output_hashes.sh BIN_DIR [WORK_DIR]}
work=${2:-$(mktemp -d)}
mkdir -p "$work"
common=(--kappa 0.297 --intensity 0.045156 --seed 7 --force)
run() {
  local name=$1; shift
  "$bin/janssen" simulate "${common[@]}" "$@" --json "$work/$name.json" > "$work/$name.log"
  printf '%s  %s\n' "$(grep -v -e '"seconds"' -e '"threads"' "$work/$name.json" | sha256sum | cut -c1-16)" "$name: $*"
}
run series_plain_t2 --solver series --depths 0.5,2,10 --paths 200000 --threads 2
run series_plain_t1 --solver series --depths 0.5,2,10 --paths 200000 --threads 1
run series_plain_target --solver series --depths 10 --target-se 2e-3 --target-quantity var --threads 2
run series_control --solver series --estimator control --depths 0.5,2,10 --paths 100000 --threads 2
run series_control_target --solver series --estimator control --depths 10 --target-se 1e-3 --target-quantity var --threads 2
run series_randomized --solver series --estimator randomized --depths 0.5,2,10 --paths 100000 --threads 2
run grid_plain --solver grid --cell 0.1 --depths 0.5,2,10 --paths 50000 --threads 2
run grid_richardson --solver grid --richardson --cell 0.1 --depths 0.5,2,10 --paths 50000 --threads 2
run grid_richardson_target --solver grid --richardson --cell 0.2 --depths 5 --target-se 3e-3 --threads 2
run mlmc_adaptive --solver mlmc --depths 2,10 --target-se 5e-3 --threads 2
run mlmc_fixed --solver mlmc --depths 2,10 --paths 100000 --threads 2
run cvode --solver cvode --depths 1,5 --paths 2000 --threads 2
"$bin/validate_moments" --quick --threads 2 --csv "$work/validate_quick.csv" > "$work/validate_quick.log"
printf '%s  %s\n' "$(sha256sum < "$work/validate_quick.csv" | cut -c1-16)" "validate_moments --quick --threads 2 (csv)"
