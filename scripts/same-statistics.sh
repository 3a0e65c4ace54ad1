#!/usr/bin/env bash
# Are the paper's statistics unchanged by a change that changes the bits (a new engine)? The statistics gate
# of issue 35: REV is "before", the working tree "after"; each side simulates its own 500-run training sets,
# Model 2 and PR-based policy, evolutions and benchmarks through the swarmkit CLI, then
# scripts/same_statistics.py compares them row by row (docs/performance.md, "Same statistics").
#
#   scripts/same-statistics.sh REV [--after-env KEY=VALUE]... [--before-env KEY=VALUE]... [--cases A,B1]
#       [--work DIR] [--runs N] [--generations G] [--reps R] [--null K] [--model1 | --no-model1]
#       [--evolved CASE=FILE]...
#   e.g. scripts/same-statistics.sh main --after-env SWARMKIT_ENGINE=lanes
#
# Each side has its own PYTHONPATH, SWARMKIT_KERNEL_DIR and NUMBA_CACHE_DIR (in the work folder). A rerun
# with the same --work resumes: products already there are kept. Uses the swarmkit environment on PATH
# (make setup; then . .venv/bin/activate). Prints the table; exit status 0 when every row passes, 1 otherwise.
set -euo pipefail
cd "$(dirname "$0")/.."
usage="usage: scripts/same-statistics.sh REV [--after-env K=V] [--before-env K=V] [--cases A,B1,B2,C] [--work DIR]
    [--runs N] [--vs-runs N] [--generations G] [--reps R] [--null K] [--seed S] [--model1|--no-model1] [--evolved CASE=FILE]"
REV=${1:?$usage}
shift
if ! git rev-parse --verify -q "$REV^{commit}" > /dev/null; then
    echo "same-statistics: $REV is not a git revision of $(pwd)" >&2
    exit 2
fi
BEFORE_ENV=() AFTER_ENV=() MEASURE=() COMMON=() EVOLVED=() WORK=""
while (($#)); do
    case $1 in
        --after-env | --before-env)
            [[ ${2-} == [A-Za-z_]*=* ]] || { echo "same-statistics: $1 needs KEY=VALUE, got '${2-}'" >&2; exit 2; }
            if [[ $1 == --after-env ]]; then AFTER_ENV+=("$2"); else BEFORE_ENV+=("$2"); fi
            shift 2 ;;
        --cases)
            [[ ${2-} =~ ^(A|B1|B2|C)(,(A|B1|B2|C))*$ ]] \
                || { echo "same-statistics: --cases '${2-}': a comma-separated list of A, B1, B2, C" >&2; exit 2; }
            COMMON+=(--cases "$2"); shift 2 ;;
        --model1 | --no-model1) COMMON+=("$1"); shift ;;
        --work) WORK=${2:?--work needs a folder}; shift 2 ;;
        --evolved)
            file=${2#*=}
            [[ -f $file ]] || { echo "same-statistics: --evolved ${2-}: no policy file '$file'" >&2; exit 2; }
            EVOLVED+=(--evolved "${2%%=*}=$(realpath "$file")"); shift 2 ;;
        --runs | --vs-runs | --generations | --reps | --null | --seed)
            [[ ${2-} =~ ^[0-9]+$ ]] || { echo "same-statistics: $1 needs a whole number, got '${2-}'" >&2; exit 2; }
            MEASURE+=("$1" "$2"); shift 2 ;;
        -h | --help) echo "$usage"; exit 0 ;;
        *) echo "same-statistics: unknown option '$1'"$'\n'"$usage" >&2; exit 2 ;;
    esac
done
[[ -n $WORK ]] || WORK=$(mktemp -d /tmp/swarmkit-same-statistics.XXXXXX)
mkdir -p "$WORK"
WORK=$(realpath "$WORK")
# A rerun resumes from what the work folder holds: only for the same revision
REV_HASH=$(git rev-parse "$REV^{commit}")
if [[ -f $WORK/before.rev && $(cat "$WORK/before.rev") != "$REV_HASH" ]]; then
    echo "same-statistics: $WORK holds the products of $(cat "$WORK/before.rev"), not of $REV ($REV_HASH):" \
        "give another --work" >&2
    exit 2
fi
echo "$REV_HASH" > "$WORK/before.rev"
[[ -d $WORK/rev ]] || git worktree add --detach -q "$WORK/rev" "$REV_HASH"
trap 'git worktree remove --force "$WORK/rev"' EXIT
GATE=$(pwd)/scripts/same_statistics.py

side() {  # side NAME SRC ENV...: one side's measurements with its own code, caches and environment
    local name=$1 src=$2
    shift 2
    env "$@" PYTHONPATH="$src" SWARMKIT_KERNEL_DIR="$WORK/$name/.kernels" NUMBA_CACHE_DIR="$WORK/$name/.numba" \
        python "$GATE" measure --side "$name" --work "$WORK" "${COMMON[@]}" "${MEASURE[@]}" \
        ${EXTRA[@]+"${EXTRA[@]}"}
}

echo "same-statistics: $REV ($(git rev-parse --short "$REV")) before, the working tree after, in $WORK"
echo "same-statistics: before env: ${BEFORE_ENV[*]:-(none)}; after env: ${AFTER_ENV[*]:-(none)}"
start=$SECONDS
EXTRA=(${EVOLVED[@]+"${EVOLVED[@]}"})
side before "$WORK/rev/src" ${BEFORE_ENV[@]+"${BEFORE_ENV[@]}"}
EXTRA=(--fixed-from "$WORK/before" ${EVOLVED[@]+"${EVOLVED[@]}"})
side after "$(pwd)/src" ${AFTER_ENV[@]+"${AFTER_ENV[@]}"}
echo "same-statistics: both sides measured in $((SECONDS - start)) s"
PYTHONPATH=$(pwd)/src python "$GATE" compare --work "$WORK" "${COMMON[@]}"
