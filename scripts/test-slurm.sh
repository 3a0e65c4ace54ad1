#!/usr/bin/env bash
# `make test-slurm`: the SLURM profile end to end on a real single-node SLURM cluster on this machine.
#
#   1. starts the local cluster (scripts/slurm-local.sh start; as root; installs Debian packages if missing)
#   2. runs the tiny configuration twice in a scratch directory, from copies of the workflow:
#        local/  snakemake -j2 reproduce-paper --configfile config/test.yaml
#        slurm/  snakemake --workflow-profile profiles/slurm reproduce-paper --configfile config/test.yaml
#   3. checks that the SLURM run left nothing to do, and that both results/ trees hold the same files with
#      byte-identical datasets, models, policies and reports (scripts/compare-results.py)
#   4. stops the cluster, unless it was already up before.
#
# Environment: SNAKEMAKE (the snakemake to use; default: the one on PATH), SCRATCH (default: a new
# directory under /tmp, removed on success), STATUS_SECONDS (first status check after submitting, passed to
# --slurm-init-seconds-before-status-checks; default 5 here, the profile's 40 is for shared clusters),
# LOCAL_RUN (default 1; 0: only the SLURM run and its nothing-left-to-do check, its results kept in
# $SCRATCH/slurm/results for the caller to compare: CI compares them with the test suite's own tiny run,
# tests/test_workflow.py and SWARMKIT_KEEP_TINY_RESULTS, rather than running the configuration a third time).
set -euo pipefail
cd "$(dirname "$0")/.."
REPO=$(pwd)
SNAKEMAKE=${SNAKEMAKE:-snakemake}
STATUS_SECONDS=${STATUS_SECONDS:-5}
LOCAL_RUN=${LOCAL_RUN:-1}
[[ $LOCAL_RUN == 0 || $LOCAL_RUN == 1 ]] || { echo "test-slurm: error: LOCAL_RUN=$LOCAL_RUN: expected 0 or 1" >&2; exit 2; }
die() { echo "test-slurm: error: $*" >&2; exit 1; }
command -v "$SNAKEMAKE" >/dev/null || die "no $SNAKEMAKE on PATH (run 'make setup' first)"
"$SNAKEMAKE" --help 2>/dev/null | grep -q -- --slurm-logdir ||
    die "snakemake-executor-plugin-slurm is not installed (pip install -e '.[cluster]')"

was_up=0
scripts/slurm-local.sh status >/dev/null 2>&1 && was_up=1
scripts/slurm-local.sh start
if [[ $was_up -eq 0 ]]; then trap 'scripts/slurm-local.sh stop' EXIT; fi

if [[ -z ${SCRATCH:-} ]]; then
    SCRATCH=$(mktemp -d /tmp/swarmkit-test-slurm.XXXXXX)
    remove_scratch=1
else
    remove_scratch=0
fi
echo "test-slurm: scratch directory $SCRATCH"
runs=(slurm)
[[ $LOCAL_RUN -eq 1 ]] && runs=(local slurm)
for run in "${runs[@]}"; do
    rm -rf "${SCRATCH:?}/$run"
    mkdir -p "$SCRATCH/$run"
    # requirements.lock too: the environment record names the lock beside the Snakefile, as in the repository
    cp -r "$REPO/Snakefile" "$REPO/workflow" "$REPO/config" "$REPO/profiles" "$REPO/requirements.lock" "$SCRATCH/$run/"
done

# The two runs go side by side: the SLURM run mostly waits (job start-up, status polls), the local one fills
# the gaps.
SECONDS=0
local_pid=
if [[ $LOCAL_RUN -eq 1 ]]; then
    (cd "$SCRATCH/local" && exec "$SNAKEMAKE" -j2 reproduce-paper --configfile config/test.yaml) \
        >"$SCRATCH/local.log" 2>&1 &
    local_pid=$!
fi
(cd "$SCRATCH/slurm" && "$SNAKEMAKE" --workflow-profile profiles/slurm reproduce-paper --configfile config/test.yaml \
    --slurm-init-seconds-before-status-checks "$STATUS_SECONDS") >"$SCRATCH/slurm.log" 2>&1 ||
    { tail -n 80 "$SCRATCH/slurm.log"; [[ -z $local_pid ]] || kill "$local_pid" 2>/dev/null; die "the SLURM run failed (log: $SCRATCH/slurm.log)"; }
echo "test-slurm: SLURM run: ${SECONDS} s, $(grep -c 'has been submitted with SLURM jobid' "$SCRATCH/slurm.log") SLURM jobs"
if [[ -n $local_pid ]]; then
    local_rc=0
    wait "$local_pid" || local_rc=$?
    [[ $local_rc -eq 0 ]] || { tail -n 50 "$SCRATCH/local.log"; die "the local run failed (log: $SCRATCH/local.log)"; }
    echo "test-slurm: local -j2 run done ($(grep -m1 -o 'Elapsed time: [0-9:.]*' "$SCRATCH/local.log"))"
fi

# Nothing may be left to do, and the two runs must agree.
(cd "$SCRATCH/slurm" && "$SNAKEMAKE" --workflow-profile profiles/slurm -n reproduce-paper --configfile config/test.yaml) \
    >"$SCRATCH/dryrun.log" 2>&1
grep -q "Nothing to be done" "$SCRATCH/dryrun.log" ||
    { cat "$SCRATCH/dryrun.log"; die "the SLURM run left jobs to do"; }
if [[ $LOCAL_RUN -eq 0 ]]; then
    echo "test-slurm: OK (SLURM run only; its results, to compare: $SCRATCH/slurm/results)"
    exit 0
fi
"${PYTHON:-python3}" scripts/compare-results.py "$SCRATCH/local/results" "$SCRATCH/slurm/results"
if [[ $remove_scratch -eq 1 ]]; then rm -rf "$SCRATCH"; fi
echo "test-slurm: OK"
