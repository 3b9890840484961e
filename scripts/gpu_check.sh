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
# Steps, each under its own time limit (seconds): a. versions and one jitted MJX step (25), then
# every module steps b-d import, loaded with nothing run (15: a wheel missing from the carried set
# fails here in one line); b. the MJX parity subset, Hopper, HalfCheetah and the maze, at the GPU
# tolerances (70); c. Hopper and HalfCheetah at 1, 10, 100 and 1,020 worlds of 1000-step episodes
# (90); d. a real launcher=fleet backend=mjx fleet of Fig 5's 60 Hopper runs, fixed 1000-step
# episodes (70). With the wheel install (40), nvidia-smi (10), pip list (10), reading the parity
# result (5) and 3 s of grace before each KILL (8 x 3), at most 359 s in all: under 6 minutes.
# Exit 0 only if every step passed; a missing package with no wheels fails at once in one line,
# and a skipped test counts as a failure. GPU_CHECK_TINY=1: tiny sizes (the CPU rehearsal).
set -uo pipefail
cd "$(dirname "$0")/.."
PYTHON=${PYTHON:-python3}
WHEELS=${WHEELS:-wheels}
SITE=${SITE:-/tmp/site}
# What is carried: scripts/gpu_wheels.txt, the one list (what the image, scripts/gpu_image.txt, lacks)
WHEELS_NEEDED=$(sed -e 's/#.*//' -e '/^[[:space:]]*$/d' scripts/gpu_wheels.txt)

if [ "${1:-}" = download ]; then  # for the GPU machine's Python (3.12 on this workplace's GPU image)
  mkdir -p "$WHEELS"
  for spec in $WHEELS_NEEDED; do
    $PYTHON -m pip download -q --no-deps --only-binary=:all: --python-version "${NODE_PYTHON:-3.12}" \
      --implementation cp --platform manylinux_2_28_x86_64 --platform manylinux_2_27_x86_64 \
      --platform manylinux_2_17_x86_64 --platform manylinux2014_x86_64 --platform manylinux1_x86_64 \
      -d "$WHEELS" "$spec" 2>/dev/null \
      || $PYTHON -m pip wheel -q --no-deps -w "$WHEELS" "$spec" \
      || { echo "gpu_check: download: $spec: neither a wheel nor a source archive that builds"; exit 1; }
  done  # a source archive only (antlr4-python3-runtime): a pure-Python wheel built here
  du -sh "$WHEELS"
  exit 0
fi

MODE=check
if [ "${1:-}" = bench ]; then MODE=bench; shift; fi  # make bench-gpu offline: the install below, then the bench
OUT=${1:?usage: scripts/gpu_check.sh OUT_DIR | scripts/gpu_check.sh bench OUT_DIR [bench args] | scripts/gpu_check.sh download}
shift
mkdir -p "$OUT"
[ $MODE = check ] && exec > >(tee -a "$OUT/log.txt") 2>&1
[ $MODE = check ] && { (timeout -k 3 10 nvidia-smi || echo "no nvidia-smi") > "$OUT/nvidia-smi.txt" 2>&1; }

if ! $PYTHON -c "import mujoco, mujoco.mjx, gymnasium, hydra" 2>/dev/null; then
  if ! ls "$WHEELS"/*.whl >/dev/null 2>&1; then
    echo "gpu_check: mujoco, mujoco-mjx, gymnasium or hydra missing and no wheels in $WHEELS/ (scripts/gpu_check.sh download, then carry $WHEELS)"
    exit 3
  fi
  # beside the machine's own packages (its JAX and torch stay as they are), without the index
  timeout -k 3 40 $PYTHON -m pip install -q --no-index --no-deps --no-compile --no-cache-dir --upgrade --target "$SITE" "$WHEELS"/*.whl \
    || { echo "gpu_check: installing the wheels from $WHEELS/ failed"; exit 3; }
  export PYTHONPATH="$SITE${PYTHONPATH:+:$PYTHONPATH}"
fi
export PYTHONPATH="$PWD${PYTHONPATH:+:$PYTHONPATH}" PYTHONUNBUFFERED=1 NSBENCH_REQUIRE_MJX=1
[ $MODE = bench ] && exec $PYTHON -m nsbench.bench --parts mjx --out "$OUT" "$@"
timeout -k 3 10 $PYTHON -m pip list --format=freeze > "$OUT/versions.txt" 2>/dev/null

# the steps' limits in seconds (the CPU rehearsal raises them: JAX compiles slowly on a CPU)
read -r LIMIT_VERSIONS LIMIT_PARITY LIMIT_WORLDS LIMIT_FLEET <<< "${GPU_CHECK_LIMITS:-25 70 90 70}"
status=0
step() {  # name, seconds, command...: one step under its limit; a cut-off step says so in one line
  local name=$1 limit=$2; shift 2
  timeout -k 3 "$limit" "$@"; local rc=$?  # -k: a step that ignores the TERM is killed 3 s later
  if [ $rc -ne 0 ]; then
    { [ $rc -eq 124 ] || [ $rc -eq 137 ]; } && echo "{\"step\": \"$name\", \"ok\": false, \"error\": \"cut off after ${limit}s\"}" >> "$OUT/gpu_check.jsonl"
    echo "gpu_check: step $name failed (exit $rc)"; status=1
  fi
  return $rc
}
step versions "$LIMIT_VERSIONS" $PYTHON -m nsbench.bench.gpu_check versions "$OUT" || { echo "gpu_check: stopping: see $OUT/log.txt"; exit 3; }
step imports "${LIMIT_IMPORTS:-15}" $PYTHON -m nsbench.bench.gpu_check imports "$OUT" || { echo "gpu_check: stopping: see $OUT/log.txt"; exit 3; }
PARITY=${GPU_CHECK_PARITY:-"hopper or half_cheetah or maze or Hopper or HalfCheetah or PointMaze"}
step parity "$LIMIT_PARITY" $PYTHON -m pytest -p no:cacheprovider -q -rs tests/envs/test_mjx.py -k "$PARITY" \
  --junitxml="$OUT/parity.xml"
timeout -k 3 5 $PYTHON - "$OUT" <<'PY'
import json, sys, xml.etree.ElementTree as ET
from pathlib import Path
out = Path(sys.argv[1])
try:
    s = ET.parse(out / "parity.xml").getroot().find("testsuite") or ET.parse(out / "parity.xml").getroot()
    rec = {k: int(s.get(k, 0)) for k in ("tests", "failures", "errors", "skipped")}
except (OSError, ET.ParseError) as exc:
    rec = {"tests": 0, "failures": 0, "errors": 1, "skipped": 0, "error": str(exc)}
rec.update(step="parity", ok=rec["tests"] > 0 and rec["failures"] + rec["errors"] + rec["skipped"] == 0)
open(out / "gpu_check.jsonl", "a").write(json.dumps(rec) + "\n")
print(json.dumps(rec))
sys.exit(0 if rec["ok"] else 1)
PY
[ $? -eq 0 ] || { echo "gpu_check: the parity subset did not pass in full (a skip counts as a failure)"; status=1; }
step worlds "$LIMIT_WORLDS" $PYTHON -m nsbench.bench.gpu_check worlds "$OUT"
step fleet "$LIMIT_FLEET" $PYTHON -m nsbench.bench.gpu_check fleet "$OUT"
echo "gpu_check: exit $status; every result is in $OUT/gpu_check.jsonl"
exit $status
