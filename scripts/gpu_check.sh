#!/usr/bin/env bash
# backend=mjx on a GPU machine, in one command that fits a device window (<= 6 min, compiles
# included), every result written under OUT_DIR the moment it exists:
#
#   scripts/gpu_check.sh download        on a machine with the package index: the wheels a GPU machine
#                                        without network lacks, into wheels/ (scripts/gpu_wheels.txt)
#   scripts/gpu_check.sh OUT_DIR         on the GPU machine: install from wheels/ (if the packages are
#                                        missing), then the steps below; OUT_DIR/gpu_check.jsonl gets one
#                                        JSON line per result, OUT_DIR/log.txt the whole output
#   scripts/gpu_check.sh bench OUT_DIR   the same install, then the whole mjx bench (make bench-gpu
#                                        where there is no .venv and wheels/ was carried; no time limit)
#
# Steps: a. versions and one jitted MJX step, then every module the later steps import, loaded
# with nothing run (a package neither carried nor on the machine fails here, in one line); b. the
# MJX parity subset, Hopper, HalfCheetah and the maze, at the GPU tolerances; c. Hopper and
# HalfCheetah at 1,020, 1, 100 and 10 worlds of 1000-step episodes, the 1,020 first (a step cut
# off keeps the rows it measured); d. a launcher=fleet backend=mjx fleet of Fig 5's 60 Hopper runs,
# fixed 1000-step episodes, a line per generation. Each command runs under its limit in LIMITS
# (seconds) and is killed GRACE seconds after its TERM: in all at most sum(LIMITS) + GRACE x their
# number = 325 + 30 = 355 s, under 6 minutes (tests/integration/test_gpu_check.py adds it up).
# Exit 0 only if every step passed; a missing package with no wheels fails at once in one line,
# and a skipped test counts as a failure. GPU_CHECK_TINY=1: tiny sizes (the CPU rehearsal);
# GPU_CHECK_LIMITS="name=seconds ...": other limits (the rehearsal: JAX compiles slowly on a CPU).
set -uo pipefail
CALLER=$PWD
cd "$(dirname "$0")/.."
absolute() { case "$1" in /*) echo "$1" ;; *) echo "$CALLER/$1" ;; esac; }
PYTHON=${PYTHON:-python3}
WHEELS=$(absolute "${WHEELS:-wheels}")
SITE=${SITE:-/tmp/site}
LIMITS="precheck=10 nvidia_smi=5 install=30 pip_list=5 versions=25 imports=30 parity=55 parity_read=5 worlds=70 fleet=90"
GRACE=3
for kv in $LIMITS ${GPU_CHECK_LIMITS:-}; do declare "LIMIT_${kv%%=*}=${kv#*=}"; done
limited() { local name=$1; shift; local var="LIMIT_$name"; timeout -k "$GRACE" "${!var}" "$@"; }
# What is carried: scripts/gpu_wheels.txt, the one list (what the image, scripts/gpu_image.txt, lacks)
WHEELS_NEEDED=$(sed -e '/^[[:space:]]*#/d' -e '/^[[:space:]]*$/d' -e 's/[[:space:]]*#[[:space:]]*/#/' scripts/gpu_wheels.txt)

if [ "${1:-}" = download ]; then  # for the GPU machine's Python (3.12 on this workplace's GPU image)
  mkdir -p "$WHEELS" && rm -f "$WHEELS"/*.whl  # one version of each: two would stop the install there
  for line in $WHEELS_NEEDED; do
    spec=${line%%#*}
    if [ "${line#*#}" = build ]; then  # a source archive only: a pure-Python wheel built here
      $PYTHON -m pip wheel -q --no-deps -w "$WHEELS" "$spec" || { echo "gpu_check: download: building $spec failed"; exit 1; }
      continue
    fi
    $PYTHON -m pip download -q --no-deps --only-binary=:all: --python-version "${NODE_PYTHON:-3.12}" \
      --implementation cp --platform manylinux_2_28_x86_64 --platform manylinux_2_27_x86_64 \
      --platform manylinux_2_17_x86_64 --platform manylinux2014_x86_64 --platform manylinux1_x86_64 \
      -d "$WHEELS" "$spec" || { echo "gpu_check: download: no cp${NODE_PYTHON:-3.12} wheel of $spec"; exit 1; }
  done
  du -sh "$WHEELS"
  exit 0
fi

MODE=check
if [ "${1:-}" = bench ]; then MODE=bench; shift; fi  # make bench-gpu offline: the install below, then the bench
USAGE="usage: scripts/gpu_check.sh OUT_DIR | scripts/gpu_check.sh bench OUT_DIR [bench arguments] | scripts/gpu_check.sh download"
[ $# -ge 1 ] || { echo "$USAGE"; exit 2; }
OUT=$(absolute "$1"); shift
[ $MODE = check ] && [ $# -gt 0 ] && { echo "gpu_check: unexpected arguments after OUT_DIR: $* ($USAGE)"; exit 2; }
mkdir -p "$OUT"
if [ $MODE = check ] && [ -e "$OUT/gpu_check.jsonl" ]; then  # a rerun must not mix its lines with an earlier run's
  echo "gpu_check: $OUT already holds a check's results (gpu_check.jsonl): give another OUT_DIR"; exit 2
fi
[ $MODE = check ] && { exec > >(tee -a "$OUT/log.txt") 2>&1; TEE=$!; }
# one compilation cache for every step's process: a program compiled once (or by an earlier check) is reused
export JAX_COMPILATION_CACHE_DIR=${JAX_COMPILATION_CACHE_DIR:-/tmp/nsbench-jax-cache} JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS=1
[ $MODE = check ] && { (limited nvidia_smi nvidia-smi || echo "no nvidia-smi") > "$OUT/nvidia-smi.txt" 2>&1; }

if ! limited precheck $PYTHON -c "import mujoco, mujoco.mjx, gymnasium, hydra" 2>/dev/null; then
  if ! ls "$WHEELS"/*.whl >/dev/null 2>&1; then
    echo "gpu_check: mujoco, mujoco-mjx, gymnasium or hydra missing and no wheels in $WHEELS/ (scripts/gpu_check.sh download, then carry $WHEELS)"
    exit 3
  fi
  # beside the machine's own packages (its JAX and torch stay as they are), without the index
  limited install $PYTHON -m pip install -q --no-index --no-deps --no-compile --no-cache-dir --upgrade --target "$SITE" "$WHEELS"/*.whl \
    || { echo "gpu_check: installing the wheels from $WHEELS/ failed"; exit 3; }
  export PYTHONPATH="$SITE${PYTHONPATH:+:$PYTHONPATH}"
fi
export PYTHONPATH="$PWD${PYTHONPATH:+:$PYTHONPATH}" PYTHONUNBUFFERED=1 NSBENCH_REQUIRE_MJX=1
[ $MODE = bench ] && exec $PYTHON -m nsbench.bench --parts mjx --out "$OUT" "$@"
limited pip_list $PYTHON -m pip list --format=freeze > "$OUT/versions.txt" 2>/dev/null

status=0
step() {  # name, command...: one step under its limit; a cut-off step says so in one line
  local name=$1; shift
  limited "$name" "$@"; local rc=$?
  if [ $rc -eq 124 ] || [ $rc -eq 137 ]; then
    local var="LIMIT_$name" how="cut off after ${!var}s"
    [ $rc -eq 137 ] && how="killed (${!var}s and ${GRACE}s of grace passed, or out of memory)"
    echo "{\"step\": \"$name\", \"ok\": false, \"error\": \"$how\"}" >> "$OUT/gpu_check.jsonl"
    echo "gpu_check: step $name $how"
  elif [ $rc -ne 0 ] && [ $rc -ne 3 ]; then  # 3: the step has said why in one line itself
    echo "gpu_check: step $name failed (exit $rc)"
  fi
  [ $rc -eq 0 ] || status=1
  return $rc
}
# a version mismatch or a missing package (exit 3) stops the check; a step cut off does not
step versions $PYTHON -m nsbench.bench.gpu_check versions "$OUT"; [ $? -eq 3 ] && exit 3
step imports $PYTHON -m nsbench.bench.gpu_check imports "$OUT"; [ $? -eq 3 ] && exit 3
PARITY=${GPU_CHECK_PARITY:-"hopper or half_cheetah or maze or Hopper or HalfCheetah or PointMaze"}
# no plugin the machine happens to have (so not pyproject's -n: xdist is not loaded): only what the tests need
step parity env PYTEST_DISABLE_PLUGIN_AUTOLOAD=1 $PYTHON -m pytest -p no:cacheprovider -o "addopts=-m 'not slow'" -q -rs tests/envs/test_vec_mjx.py \
  -k "$PARITY" --junitxml="$OUT/parity.xml"
limited parity_read $PYTHON - "$OUT" <<'PY'
import json, sys, xml.etree.ElementTree as ET
from pathlib import Path
out = Path(sys.argv[1])
try:
    root = ET.parse(out / "parity.xml").getroot()
    suite = root.find("testsuite")
    s = root if suite is None else suite
    rec = {k: int(s.get(k, 0)) for k in ("tests", "failures", "errors", "skipped")}
except (OSError, ET.ParseError) as exc:
    rec = {"tests": 0, "failures": 0, "errors": 1, "skipped": 0, "error": str(exc)}
backend = json.loads((out / "gpu_check.jsonl").read_text().splitlines()[0]).get("backend")
rec.update(step="parity", tolerances="cpu" if backend == "cpu" else "gpu",
           ok=rec["tests"] > 0 and rec["failures"] + rec["errors"] + rec["skipped"] == 0)
open(out / "gpu_check.jsonl", "a").write(json.dumps(rec) + "\n")
print(json.dumps(rec))
sys.exit(0 if rec["ok"] else 1)
PY
[ $? -eq 0 ] || { echo "gpu_check: the parity subset did not pass in full (a skip counts as a failure)"; status=1; }
step worlds $PYTHON -m nsbench.bench.gpu_check worlds "$OUT"
step fleet $PYTHON -m nsbench.bench.gpu_check fleet "$OUT"
echo "gpu_check: exit $status; every result is in $OUT/gpu_check.jsonl"
exec >&- 2>&-  # let tee write the last lines to log.txt before the script returns
wait "$TEE" 2>/dev/null
exit $status
