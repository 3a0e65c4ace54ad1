#!/usr/bin/env bash
# Are the paper's simulations unchanged by a change to the code? Simulates the same small datasets and
# evolutions with git revision REV and with the working tree, then compares them file by file.
#
#   scripts/same-science.sh REV            e.g. scripts/same-science.sh main (the working tree against main)
#
# Per case (A, B1, B2, C): 24 runs in the 20 m square, 12 in random rooms, 2 under the pymunk engine (20 s);
# a 2-generation standard evolution (population 8) of B1 and of C. Datasets and evolved policies must be
# byte-identical (SHA-256), and logbooks too except their measured `wall_s` column. Each side compiles into
# its own numba cache. Uses the swarmkit environment on PATH (make setup; then . .venv/bin/activate).
# Prints the comparison; exit status 0 when both sides agree, 1 when they do not. A change that changes the
# bits on purpose (a new engine) is judged by its statistics instead: scripts/same-statistics.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
REV=${1:?usage: scripts/same-science.sh REV}
WORK=$(mktemp -d /tmp/swarmkit-same-science.XXXXXX)
git worktree add --detach -q "$WORK/rev" "$REV"
trap 'git worktree remove --force "$WORK/rev"' EXIT

simulate_all() {  # simulate_all SRC OUT
    local src=$1 out=$2
    mkdir -p "$out"
    export PYTHONPATH=$src SWARMKIT_KERNEL_DIR=$out/.kernels NUMBA_CACHE_DIR=$out/.numba
    for c in A B1 B2 C; do
        python -m swarmkit simulate "$c" --out "$out/$c-square20" --runs 24 --dataset same-a --seed 7 --no-progress
        python -m swarmkit simulate "$c" --out "$out/$c-rooms" --runs 12 --dataset same-b --arena random \
            --seed 7 --no-progress
        python -m swarmkit simulate "$c" --out "$out/$c-pymunk" --runs 2 --dataset same-c --engine pymunk \
            --duration 20 --seed 7 --no-progress
    done
    for c in B1 C; do
        python -m swarmkit evolve "$c" --out-logbook "$out/evolve-$c.csv" --out-policy "$out/evolve-$c.yaml" \
            --generations 2 --population 8 --seed 7 --no-progress 2>/dev/null
        # the logbook without its measured wall-clock column (the last one)
        rev "$out/evolve-$c.csv" | cut -d, -f2- | rev > "$out/evolve-$c.no-wall.csv"
        rm "$out/evolve-$c.csv"
    done
    unset PYTHONPATH SWARMKIT_KERNEL_DIR NUMBA_CACHE_DIR
    (cd "$out" && find . -path ./.kernels -prune -o -path ./.numba -prune -o -type f -print | sort \
        | xargs sha256sum)
}

echo "same-science: $REV ($(git rev-parse --short "$REV")) against the working tree, in $WORK"
simulate_all "$WORK/rev/src" "$WORK/before" > "$WORK/before.sha256"
simulate_all "$(pwd)/src" "$WORK/after" > "$WORK/after.sha256"
n=$(wc -l < "$WORK/after.sha256")
if diff "$WORK/before.sha256" "$WORK/after.sha256"; then
    echo "same-science: OK, $n files byte-identical"
else
    echo "same-science: DIFFERENT (the lines above)"
    exit 1
fi
