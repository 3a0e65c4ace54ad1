#!/usr/bin/env bash
# A real single-node SLURM cluster on this (Debian) machine, from Debian's own packages, for testing the
# SLURM profile (profiles/slurm) end to end. Run as root.
#
#   scripts/slurm-local.sh start    install what is missing, write the configuration, start the daemons
#   scripts/slurm-local.sh status   what runs, and the node as SLURM sees it
#   scripts/slurm-local.sh stop     cancel the jobs left in its partition, then stop the daemons this script
#                                   started (and nothing else)
#
# What runs: munged (authentication), a MariaDB server of its own (own data directory, socket and port
# 127.0.0.1:$SLURM_LOCAL_DB_PORT), slurmdbd (accounting: the executor plugin reads job states with
# `sacct`, which needs it), slurmctld and slurmd. The node is sized from `slurmd -C` (this machine's
# CPUs and memory). `start` is idempotent: what already runs is left as it is. Daemons found running
# that this script did not start (a munged, say) are used, never stopped.
#
# State (configuration copies, logs, spool, database files, pids) lives in $SLURM_LOCAL_STATE
# (default /var/lib/swarmkit-slurm). The configuration goes to /etc/slurm/slurm.conf and
# /etc/slurm/slurmdbd.conf, where SLURM's commands look for it; the script refuses to overwrite
# configuration files that it did not write.
#
# Environment: SLURM_LOCAL_STATE, SLURM_LOCAL_DB_PORT (3307), SLURM_LOCAL_PARTITION (debug),
# SLURM_LOCAL_ACCOUNT (swarmkit), SLURM_LOCAL_CLUSTER (swarmkit-local).
set -euo pipefail

STATE=${SLURM_LOCAL_STATE:-/var/lib/swarmkit-slurm}
DB_PORT=${SLURM_LOCAL_DB_PORT:-3307}
PARTITION=${SLURM_LOCAL_PARTITION:-debug}
ACCOUNT=${SLURM_LOCAL_ACCOUNT:-swarmkit}
CLUSTER=${SLURM_LOCAL_CLUSTER:-swarmkit-local}
CONF_DIR=/etc/slurm
MARKER="# Written by swarmkit scripts/slurm-local.sh"
PACKAGES=(munge slurm-wlm slurm-client slurmdbd mariadb-server mariadb-client)
STARTED=$STATE/started        # "name pid" for each daemon this script started

say() { echo "slurm-local: $*"; }
die() { echo "slurm-local: error: $*" >&2; exit 1; }

alive() { [[ -n ${1:-} ]] && kill -0 "$1" 2>/dev/null; }

# pid recorded for a daemon this script started, if that process still runs
our_pid() {
    local name=$1 pid
    [[ -f $STARTED ]] || return 1
    pid=$(awk -v n="$name" '$1 == n {p = $2} END {print p}' "$STARTED")
    alive "$pid" && echo "$pid"
}

record() {  # name pid: remember that we started it (atomic rewrite)
    local tmp
    tmp=$(mktemp "$STATE/.started.XXXXXX")
    { [[ -f $STARTED ]] && awk -v n="$1" '$1 != n' "$STARTED"; echo "$1 $2"; } >"$tmp"
    mv -f "$tmp" "$STARTED"
}

forget() {
    local tmp
    [[ -f $STARTED ]] || return 0
    tmp=$(mktemp "$STATE/.started.XXXXXX")
    awk -v n="$1" '$1 != n' "$STARTED" >"$tmp"
    mv -f "$tmp" "$STARTED"
}

wait_for() {  # seconds description command...: poll until the command succeeds
    local secs=$1 what=$2
    shift 2
    local i
    for ((i = 0; i < secs * 2; i++)); do
        if "$@" >/dev/null 2>&1; then return 0; fi
        sleep 0.5
    done
    return 1
}

write_atomic() {  # path mode: stdin to path, atomically; an identical file is left untouched
    local path=$1 mode=$2 tmp
    tmp=$(mktemp "$path.XXXXXX")
    cat >"$tmp"
    chmod "$mode" "$tmp"
    if cmp -s "$tmp" "$path"; then rm -f "$tmp"; else mv -f "$tmp" "$path"; fi
}

check_ours() {  # refuse to overwrite a configuration that someone else wrote
    local path=$1
    if [[ -e $path ]] && ! head -n1 "$path" | grep -qF "$MARKER"; then
        die "$path exists and was not written by this script (a real SLURM installation?); refusing to" \
            "overwrite it. Move it away to use the local test cluster."
    fi
}

install_packages() {
    local missing=()
    command -v munged >/dev/null || missing+=(munge)
    command -v slurmctld >/dev/null || missing+=(slurm-wlm)
    command -v slurmd >/dev/null || missing+=(slurm-wlm)
    command -v sbatch >/dev/null || missing+=(slurm-client)
    command -v sacct >/dev/null || missing+=(slurm-client)
    command -v slurmdbd >/dev/null || missing+=(slurmdbd)
    command -v mariadbd >/dev/null || missing+=(mariadb-server)
    command -v mariadb >/dev/null || missing+=(mariadb-client)
    [[ ${#missing[@]} -eq 0 ]] && return 0
    command -v apt-get >/dev/null ||
        die "missing ${missing[*]} and no apt-get to install them (this script needs Debian or Ubuntu)"
    say "installing Debian packages: ${PACKAGES[*]}"
    export DEBIAN_FRONTEND=noninteractive
    local log
    log=$(mktemp /tmp/slurm-local-apt.XXXXXX.log)
    if ! { apt-get update && apt-get install -y --no-install-recommends "${PACKAGES[@]}"; } >"$log" 2>&1; then
        tail -n 20 "$log" >&2
        die "installing ${PACKAGES[*]} failed (full output: $log)"
    fi
    rm -f "$log"
}

write_config() {
    local node cpus mem host
    host=$(hostname -s)
    # slurmd -C prints this machine's node line: NodeName=... CPUs=2 ... RealMemory=24105
    node=$(slurmd -C | head -n1) || die "slurmd -C failed"
    cpus=$(sed -n 's/.*CPUs=\([0-9]*\).*/\1/p' <<<"$node")
    mem=$(sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p' <<<"$node")
    [[ -n $cpus && -n $mem ]] || die "could not read CPUs/RealMemory from 'slurmd -C': $node"
    node=$(sed "s/^NodeName=[^ ]*/NodeName=$host/" <<<"$node")
    # Keep 5% of the memory (at least 512 MB) for the system and the daemons.
    mem=$((mem - (mem / 20 > 512 ? mem / 20 : 512)))
    node=$(sed "s/RealMemory=[0-9]*/RealMemory=$mem/" <<<"$node")

    mkdir -p "$CONF_DIR"
    check_ours "$CONF_DIR/slurm.conf"
    check_ours "$CONF_DIR/slurmdbd.conf"
    write_atomic "$CONF_DIR/slurm.conf" 644 <<EOF
$MARKER (single-node test cluster; state in $STATE)
ClusterName=$CLUSTER
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$STATE/spool/ctld
SlurmdSpoolDir=$STATE/spool/d
SlurmctldPidFile=$STATE/run/slurmctld.pid
SlurmdPidFile=$STATE/run/slurmd.pid
SlurmctldLogFile=$STATE/log/slurmctld.log
SlurmdLogFile=$STATE/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
ReturnToService=2
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU_Memory
# Accounting: slurmdbd on the local MariaDB, so that sacct (the executor plugin's status query) works.
AccountingStorageType=accounting_storage/slurmdbd
AccountingStorageHost=localhost
JobAcctGatherType=jobacct_gather/linux
JobCompType=jobcomp/none
MinJobAge=300
$node State=UNKNOWN
PartitionName=$PARTITION Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
    write_atomic "$CONF_DIR/slurmdbd.conf" 600 <<EOF
$MARKER (accounting for the single-node test cluster)
AuthType=auth/munge
DbdHost=localhost
SlurmUser=root
PidFile=$STATE/run/slurmdbd.pid
LogFile=$STATE/log/slurmdbd.log
StorageType=accounting_storage/mysql
StorageHost=127.0.0.1
StoragePort=$DB_PORT
StorageUser=slurm
StoragePass=$(cat "$STATE/db-password")
StorageLoc=slurm_acct_db
EOF
    say "node $host: $cpus CPUs, $mem MB for jobs; partition '$PARTITION'"
}

start_munge() {
    if munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
        our_pid munged >/dev/null || say "munged already running (not started by this script; left alone)"
        return 0
    fi
    if [[ ! -s /etc/munge/munge.key ]]; then
        mungekey --create --keyfile=/etc/munge/munge.key || die "could not create /etc/munge/munge.key"
    fi
    chown munge:munge /etc/munge/munge.key && chmod 400 /etc/munge/munge.key
    mkdir -p /run/munge /var/log/munge /var/lib/munge
    chown munge:munge /run/munge /var/log/munge /var/lib/munge
    runuser -u munge -- munged --pid-file=/run/munge/munged.pid ||
        die "munged did not start (see /var/log/munge/munged.log)"
    wait_for 10 munge bash -c 'munge -n | unmunge' || die "munged does not answer"
    record munged "$(cat /run/munge/munged.pid)"
    say "started munged"
}

db() { mariadb --socket="$STATE/mysql/mysqld.sock" -uroot "$@"; }

start_mariadb() {
    if ! our_pid mariadbd >/dev/null; then
        if [[ ! -d $STATE/mysql/data/mysql ]]; then
            mkdir -p "$STATE/mysql"
            rm -rf "$STATE/mysql/data.new"
            chown mysql:mysql "$STATE/mysql" && chmod 750 "$STATE/mysql"
            mariadb-install-db --user=mysql --datadir="$STATE/mysql/data.new" --skip-test-db \
                --auth-root-authentication-method=socket >"$STATE/log/mariadb-install.log" 2>&1 ||
                die "mariadb-install-db failed (see $STATE/log/mariadb-install.log)"
            mv "$STATE/mysql/data.new" "$STATE/mysql/data"
        fi
        chown -R mysql:mysql "$STATE/mysql"
        setsid mariadbd --no-defaults --user=mysql --datadir="$STATE/mysql/data" \
            --socket="$STATE/mysql/mysqld.sock" --port="$DB_PORT" --bind-address=127.0.0.1 \
            --pid-file="$STATE/mysql/mysqld.pid" --log-error="$STATE/log/mariadb.log" \
            --innodb-buffer-pool-size=128M --innodb-lock-wait-timeout=900 </dev/null >/dev/null 2>&1 &
        record mariadbd $!
        wait_for 60 mariadb mariadb-admin --socket="$STATE/mysql/mysqld.sock" ping ||
            die "MariaDB did not come up (see $STATE/log/mariadb.log)"
        say "started MariaDB on 127.0.0.1:$DB_PORT"
    fi
    local pw
    pw=$(cat "$STATE/db-password")
    db -e "CREATE DATABASE IF NOT EXISTS slurm_acct_db;
           CREATE USER IF NOT EXISTS 'slurm'@'localhost' IDENTIFIED BY '$pw';
           CREATE USER IF NOT EXISTS 'slurm'@'127.0.0.1' IDENTIFIED BY '$pw';
           GRANT ALL ON slurm_acct_db.* TO 'slurm'@'localhost';
           GRANT ALL ON slurm_acct_db.* TO 'slurm'@'127.0.0.1';" ||
        die "could not create the accounting database"
}

start_daemon() {  # name pidfile ready-check...: start a SLURM daemon unless ours already runs
    local name=$1 pidfile=$2
    shift 2
    if our_pid "$name" >/dev/null; then return 0; fi
    if pgrep -x "$name" >/dev/null; then
        die "a $name runs that this script did not start (pid $(pgrep -x "$name" | head -n1)); stop it first"
    fi
    rm -f "$pidfile"
    "$name" || die "$name did not start (see $STATE/log/$name.log)"
    wait_for 10 "$name pid" test -s "$pidfile" || die "$name wrote no pid file (see $STATE/log/$name.log)"
    record "$name" "$(cat "$pidfile")"
    wait_for 60 "$name" "$@" || die "$name does not answer (see $STATE/log/$name.log)"
    say "started $name"
}

node_ready() { sinfo -h -N -o '%T' | grep -qE '^(idle|mixed|allocated)'; }

setup_accounting() {  # cluster, account and user associations (as a real site has them)
    local user
    sacctmgr -n -P list cluster format=cluster | grep -qx "$CLUSTER" ||
        sacctmgr -i add cluster "$CLUSTER" >/dev/null || die "sacctmgr add cluster failed"
    sacctmgr -n -P list account format=account | grep -qx "$ACCOUNT" ||
        sacctmgr -i add account "$ACCOUNT" Cluster="$CLUSTER" Description="swarmkit test" >/dev/null ||
        die "sacctmgr add account failed"
    for user in root ${SUDO_USER:-}; do
        sacctmgr -n -P list assoc user="$user" account="$ACCOUNT" format=user | grep -qx "$user" ||
            sacctmgr -i add user "$user" Account="$ACCOUNT" DefaultAccount="$ACCOUNT" >/dev/null ||
            die "sacctmgr add user $user failed"
    done
}

start() {
    [[ $(id -u) -eq 0 ]] || die "run as root (it installs packages and starts system daemons)"
    install_packages
    mkdir -p "$STATE"/{run,log,spool/ctld,spool/d,mysql}
    chmod 755 "$STATE"
    chmod 700 "$STATE/run" "$STATE/spool"
    if [[ ! -s $STATE/db-password ]]; then
        (umask 077 && head -c 24 /dev/urandom | base64 | tr -d '/+=' >"$STATE/db-password.new" &&
            mv "$STATE/db-password.new" "$STATE/db-password")
    fi
    write_config
    start_munge
    start_mariadb
    start_daemon slurmdbd "$STATE/run/slurmdbd.pid" sacctmgr -n list cluster
    setup_accounting
    start_daemon slurmctld "$STATE/run/slurmctld.pid" scontrol ping
    start_daemon slurmd "$STATE/run/slurmd.pid" node_ready
    wait_for 60 node node_ready || die "the node is not up: $(sinfo -h -N -o '%N %T %E')"
    wait_for 30 sacct sacct -n -X || die "sacct does not answer"
    say "up: $(sinfo -h -o 'partition %P, %D node, %c CPUs, %m MB, %T')"
}

# Why cancel: slurmctld saves its job state and restores it at its next start, so a job left behind (a run
# interrupted) would be pending again, in front of the next run's jobs, which then wait behind it.
cancel_jobs() {
    local i left
    our_pid slurmctld >/dev/null || return 0
    left=$(squeue -h -p "$PARTITION" -o %i 2>/dev/null | tr '\n' ' ') || return 0
    [[ -n ${left// /} ]] || return 0
    say "cancelling the jobs left in partition $PARTITION: $left"
    scancel -p "$PARTITION" 2>/dev/null || true
    for ((i = 0; i < 60; i++)); do
        [[ -z $(squeue -h -p "$PARTITION" -o %i 2>/dev/null) ]] && return 0
        sleep 0.5
    done
    say "still listed after 30 s: $(squeue -h -p "$PARTITION" -o '%i %T' | tr '\n' ' ')"
}

stop() {
    local name pid i
    if [[ ! -s $STARTED ]]; then say "nothing to stop (no daemon started by this script runs)"; return 0; fi
    cancel_jobs
    for name in slurmd slurmctld slurmdbd mariadbd munged; do
        pid=$(our_pid "$name") || { forget "$name"; continue; }
        kill "$pid" 2>/dev/null || true
        for ((i = 0; i < 60; i++)); do alive "$pid" || break; sleep 0.5; done
        if alive "$pid"; then
            say "$name (pid $pid) did not stop in 30 s; killing it"
            kill -9 "$pid" 2>/dev/null || true
        fi
        forget "$name"
        say "stopped $name (pid $pid)"
    done
}

status() {
    local name pid rc=0
    for name in munged mariadbd slurmdbd slurmctld slurmd; do
        if pid=$(our_pid "$name"); then
            echo "$name: running (pid $pid, started by this script)"
        elif pgrep -x "$name" >/dev/null; then
            echo "$name: running (pid $(pgrep -x "$name" | head -n1), not started by this script)"
        else
            echo "$name: not running"
            rc=1
        fi
    done
    if [[ $rc -eq 0 ]]; then sinfo -N -o '%N %P %c %m %T' || rc=1; fi
    return $rc
}

case ${1:-} in
start) start ;;
stop) stop ;;
status) status ;;
*) echo "usage: $0 start|stop|status" >&2; exit 2 ;;
esac
