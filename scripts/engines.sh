#!/usr/bin/env bash
# Real cluster engines on this one machine, loopback only, for the engine tests
# (tests/integration/test_engines.py) and for trying launcher=slurm before a real cluster:
# SLURM from Debian's packages, with accounting (submitit reads a job's end from sacct).
#
#   scripts/engines.sh slurm-up | slurm-down | ray-up | ray-down | status
#
# slurm-up (root, Debian): installs munge, MariaDB and SLURM from Debian's packages where missing,
# writes a single-node slurm.conf from what `slurmd -C` reports, starts munge, the database,
# slurmdbd, slurmctld and slurmd in that order and waits until a job runs. Every daemon's PID file
# is in $ENGINES_DIR; *-down stops exactly those PIDs and removes their files (stale ones too).
# ray-up (any user): a one-node Ray cluster at 127.0.0.1:$RAY_PORT (6379), no dashboard, in a
# session of its own; ray-down stops that session's processes. Ray binds the machine's own address
# too (it swaps 127.0.0.1 for it), so on a shared machine keep its ports behind a firewall.
set -euo pipefail
if [ -w /run ]; then ENGINES_DIR=${ENGINES_DIR:-/run/nsbench-engines}; else ENGINES_DIR=${ENGINES_DIR:-/tmp/nsbench-engines-$(id -u)}; fi
RAY_PORT=${RAY_PORT:-6379}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
CLUSTER=nsbench
say() { echo "engines: $*" >&2; }
die() { say "error: $*"; exit 1; }

wait_for() {  # wait_for SECONDS WHAT COMMAND...: until COMMAND succeeds
  local until=$(( $(date +%s) + $1 )) what=$2; shift 2
  until "$@" >/dev/null 2>&1; do
    [ "$(date +%s)" -lt "$until" ] || die "$what did not come up in time (logs: $ENGINES_DIR/*.log)"
    sleep 0.5
  done
}

stop_pidfile() {  # stop_pidfile FILE NAME: TERM, then KILL after 20 s; the file goes either way
  local file=$1 name=$2 pid
  [ -f "$file" ] || return 0
  pid=$(cat "$file" 2>/dev/null || true)
  # that daemon still, not another process that got its PID since
  if [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null && [ "$(cat "/proc/$pid/comm" 2>/dev/null)" = "${3:-$name}" ]; then
    kill "$pid" 2>/dev/null || true
    for _ in $(seq 40); do kill -0 "$pid" 2>/dev/null || break; sleep 0.5; done
    kill -0 "$pid" 2>/dev/null && kill -9 "$pid" 2>/dev/null || true
    say "$name (pid $pid) stopped"
  else
    say "$name: stale pid file removed"
  fi
  rm -f "$file"
}

slurm_install() {
  local missing=()
  for cmd in munged mariadbd slurmdbd slurmctld slurmd sbatch sacct nft; do
    command -v "$cmd" >/dev/null 2>&1 || missing+=("$cmd")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  [ "$(id -u)" -eq 0 ] || die "missing ${missing[*]}; run as root to install them from Debian's packages"
  say "installing munge, mariadb-server, slurmdbd, slurmctld, slurmd, slurm-client, nftables (Debian)"
  apt-get update -qq >/dev/null
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
    munge mariadb-server slurmdbd slurmctld slurmd slurm-client nftables >/dev/null
}

slurm_config() {  # the node as slurmd sees it; loopback addresses only
  local node=$1 password=$2 hw
  hw=$(slurmd -C | head -1 | sed -e "s/^NodeName=[^ ]* //")  # CPUs=... RealMemory=...
  mkdir -p /etc/slurm
  cat >/etc/slurm/slurm.conf <<EOF
# written by nsbench's scripts/engines.sh slurm-up: one node, this machine, loopback only
ClusterName=$CLUSTER
SlurmctldHost=$node(127.0.0.1)
CommunicationParameters=NoInAddrAny,NoCtldInAddrAny
AuthType=auth/munge
# a requeued job waits out its credential's life before it runs again (SLURM's default 120 s)
AuthInfo=cred_expire=10
SlurmUser=slurm
SlurmctldPidFile=$ENGINES_DIR/slurm/slurmctld.pid
SlurmdPidFile=$ENGINES_DIR/slurmd.pid
SlurmctldLogFile=$ENGINES_DIR/slurmctld.log
SlurmdLogFile=$ENGINES_DIR/slurmd.log
StateSaveLocation=$ENGINES_DIR/slurm/state
SlurmdSpoolDir=$ENGINES_DIR/slurmd
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
ReturnToService=2
MinJobAge=30
KillWait=30
AccountingStorageType=accounting_storage/slurmdbd
AccountingStorageHost=127.0.0.1
JobAcctGatherType=jobacct_gather/linux
JobCompType=jobcomp/none
NodeName=$node NodeAddr=127.0.0.1 NodeHostname=$node $hw State=UNKNOWN
PartitionName=local Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
  cat >/etc/slurm/slurmdbd.conf <<EOF
# written by nsbench's scripts/engines.sh slurm-up
AuthType=auth/munge
DbdHost=localhost
DbdAddr=127.0.0.1
SlurmUser=slurm
PidFile=$ENGINES_DIR/slurm/slurmdbd.pid
LogFile=$ENGINES_DIR/slurmdbd.log
StorageType=accounting_storage/mysql
StorageHost=localhost
StorageUser=slurm
StoragePass=$password
StorageLoc=nsbench_engines_acct
EOF
  chown slurm:slurm /etc/slurm/slurmdbd.conf
  chmod 600 /etc/slurm/slurmdbd.conf
}

slurm_up() {
  slurm_install
  [ "$(id -u)" -eq 0 ] || die "slurm-up starts daemons as root"
  if [ -f "$ENGINES_DIR/slurmd.pid" ] && kill -0 "$(cat "$ENGINES_DIR/slurmd.pid")" 2>/dev/null; then
    say "SLURM is up already (scripts/engines.sh slurm-down stops it)"; return 0
  fi
  slurm_down quiet  # whatever a half-started earlier slurm-up left
  rm -rf "$ENGINES_DIR/slurm/state" "$ENGINES_DIR/slurmd"  # no job of an earlier cluster comes back
  local node password
  node=$(hostname -s)
  password=$(head -c 18 /dev/urandom | base64 | tr -dc 'A-Za-z0-9')
  mkdir -p "$ENGINES_DIR/slurm/state" "$ENGINES_DIR/slurmd" "$ENGINES_DIR/mysql" "$ENGINES_DIR/munge" /run/munge /run/mysqld
  chown -R slurm:slurm "$ENGINES_DIR/slurm"
  chown munge:munge /run/munge "$ENGINES_DIR/munge"
  chown mysql:mysql "$ENGINES_DIR/mysql" /run/mysqld
  slurm_config "$node" "$password"

  [ -s /etc/munge/munge.key ] || { mungekey --create; chown munge:munge /etc/munge/munge.key; }
  runuser -u munge -- munged --pid-file="$ENGINES_DIR/munge/munged.pid" --log-file="$ENGINES_DIR/munge/munged.log"
  wait_for 20 munge munge -n

  # the accounting database: its default unix socket (slurmdbd's client looks there), no TCP port
  [ -d /var/lib/mysql/mysql ] || mariadb-install-db --user=mysql >/dev/null
  setsid runuser -u mysql -- mariadbd --skip-networking --socket=/run/mysqld/mysqld.sock \
    --pid-file="$ENGINES_DIR/mysql/mariadb.pid" --log-error="$ENGINES_DIR/mysql/mariadb.log" </dev/null >/dev/null 2>&1 &
  wait_for 60 MariaDB mariadb --socket=/run/mysqld/mysqld.sock -e "select 1"
  # a database of its own, new at every slurm-up: job ids start again at 1 (the state is
  # cleared), and an earlier cluster's record of job 4_0 made submitit's driver take a new 4_0,
  # just submitted, for finished
  mariadb --socket=/run/mysqld/mysqld.sock <<EOF
DROP DATABASE IF EXISTS nsbench_engines_acct;
CREATE DATABASE nsbench_engines_acct;
CREATE USER IF NOT EXISTS 'slurm'@'localhost';
ALTER USER 'slurm'@'localhost' IDENTIFIED BY '$password';
GRANT ALL ON nsbench_engines_acct.* TO 'slurm'@'localhost';
EOF

  # slurmdbd (22.05) binds its port on every address and has no option to bind one: the
  # firewall keeps it (and the other two daemons' ports) to loopback
  { nft add table inet nsbench_engines &&
    nft add chain inet nsbench_engines input '{ type filter hook input priority 0; policy accept; }' &&
    nft add rule inet nsbench_engines input 'iifname != "lo" tcp dport 6817-6819 drop' &&
    touch "$ENGINES_DIR/firewall"; } \
    || say "warning: no firewall rule (nft failed): slurmdbd listens on every address; it accepts munge-signed messages only"
  slurmdbd
  wait_for 60 slurmdbd sacctmgr -n list cluster
  sacctmgr -i add cluster "$CLUSTER" >/dev/null 2>&1 || true
  slurmctld
  wait_for 60 slurmctld scontrol ping
  slurmd
  wait_for 60 "the node" sh -c "sinfo -h -o %t | grep -qE '^(idle|mix|alloc)'"
  wait_for 60 "a first job" srun -t 1 -n 1 true
  say "SLURM is up: $(sinfo -h -o '%P %D node, %c CPUs, %m MB')"
}

slurm_down() {
  if [ -f "$ENGINES_DIR/slurm/slurmctld.pid" ] && command -v scancel >/dev/null 2>&1; then
    ids=$(squeue -h -o %i 2>/dev/null || true)
    [ -z "$ids" ] || scancel --quiet --full $ids 2>/dev/null || true  # their steps (slurmstepd) end with them
    for _ in $(seq 60); do [ -z "$(squeue -h -o %i 2>/dev/null)" ] && break; sleep 0.5; done
  fi
  stop_pidfile "$ENGINES_DIR/slurmd.pid" slurmd
  stop_pidfile "$ENGINES_DIR/slurm/slurmctld.pid" slurmctld
  stop_pidfile "$ENGINES_DIR/slurm/slurmdbd.pid" slurmdbd
  stop_pidfile "$ENGINES_DIR/mysql/mariadb.pid" mariadb mariadbd
  stop_pidfile "$ENGINES_DIR/munge/munged.pid" munged
  if [ -f "$ENGINES_DIR/firewall" ]; then  # the rule this slurm-up added, no other
    nft delete table inet nsbench_engines 2>/dev/null || true
    rm -f "$ENGINES_DIR/firewall"
  fi
  [ "${1:-}" = quiet ] || say "SLURM is down"
}

ray_up() {
  local ray=${RAY:-$ROOT/.venv/bin/ray}
  [ -x "$ray" ] || die "no $ray: make installs Ray into .venv (or RAY=/path/to/ray)"
  if [ -f "$ENGINES_DIR/ray.pid" ] && kill -0 "$(cat "$ENGINES_DIR/ray.pid")" 2>/dev/null; then
    say "Ray is up already (scripts/engines.sh ray-down stops it)"; return 0
  fi
  mkdir -p "$ENGINES_DIR/ray"
  # Ray 2.61 authenticates by token by default and `ray start` aborts without one: a token of this
  # machine's own (~/.ray/auth_token; drivers started here read it too), made once
  "$ray" get-auth-token --generate >/dev/null 2>&1
  # --block: the head's processes stay children of this one session, which ray-down stops
  setsid "$ray" start --head --block --port="$RAY_PORT" --node-ip-address=127.0.0.1 --include-dashboard=false \
    --disable-usage-stats --temp-dir="$ENGINES_DIR/ray" </dev/null >"$ENGINES_DIR/ray.log" 2>&1 &
  echo $! >"$ENGINES_DIR/ray.pid"
  wait_for 120 Ray "$ray" status --address="127.0.0.1:$RAY_PORT"
  say "Ray is up: launcher=ray hydra.launcher.ray.init.address=127.0.0.1:$RAY_PORT"
}

ray_down() {  # the session ray-up started: TERM, then KILL after 60 s
  local file=$ENGINES_DIR/ray.pid pid
  [ -f "$file" ] || { say "no Ray started by ray-up here"; return 0; }
  pid=$(cat "$file")
  if kill -0 -- "-$pid" 2>/dev/null; then
    kill -TERM -- "-$pid" 2>/dev/null || true
    for _ in $(seq 120); do kill -0 -- "-$pid" 2>/dev/null || break; sleep 0.5; done
    kill -KILL -- "-$pid" 2>/dev/null || true
    say "Ray (session $pid) stopped"
  else
    say "ray: stale pid file removed"
  fi
  rm -f "$file"
}

case "${1:-}" in
  slurm-up) slurm_up ;;
  slurm-down) slurm_down ;;
  ray-up) ray_up ;;
  ray-down) ray_down ;;
  status) sinfo 2>/dev/null || say "SLURM is not up" ;;
  *) die "usage: scripts/engines.sh slurm-up|slurm-down|ray-up|ray-down|status (got '${1:-}')" ;;
esac
