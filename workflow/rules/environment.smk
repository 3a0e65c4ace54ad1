# The environment that made this results folder (swarmkit.environment): Python, the installed versions,
# requirements.lock's sha256 and every package whose installed version is not the locked one. Its parameter
# is a fingerprint of the installed versions and the lock, so a run in another environment rewrites it (a
# rerun in the same one does nothing). A local rule that runs in Snakemake's own process: that process is the
# environment the jobs get (their `swarmkit` is the one beside this Snakemake, common.smk).

from swarmkit.environment import fingerprint as _env_fingerprint
from swarmkit.environment import write_record as _write_env_record
from swarmkit.environment import drift_summary as _env_drift

LOCK_FILE = Path(workflow.basedir) / "requirements.lock"


rule environment:
    """results/environment.json: the versions and the lock's hash this run used."""
    output:
        f"{RESULTS}/environment.json",
    log:
        f"{RESULTS}/logs/environment.log",
    params:
        fingerprint=_env_fingerprint(LOCK_FILE),
    # it needs no evolution: with the standalone chain, before them (priorities.smk)
    priority: CHAIN_PRIORITY
    run:
        _write_env_record(output[0], LOCK_FILE)
        Path(log[0]).write_text(_env_drift(output[0]) + "\n")
