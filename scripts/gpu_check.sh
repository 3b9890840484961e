#!/usr/bin/env bash
# backend=mjx on a GPU machine, in one command that fits a device window (<= 6 min, compiles
# included), every result written under OUT_DIR the moment it exists:
#
#   scripts/gpu_check.sh download        on a machine with the package index: the wheels a GPU machine
#                                        without network lacks, into wheels/ (listed in WHEELS_NEEDED below)
#   scripts/gpu_check.sh OUT_DIR         on the GPU machine: install from wheels/ (if the packages are
#                                        missing), then the steps below; OUT_DIR/gpu_check.jsonl gets one
#                                        JSON line per result, OUT_DIR/log.txt the whole output
#
# Steps, each under its own time limit (seconds): a. versions and one jitted MJX step (30);
# b. the MJX parity subset, Hopper, HalfCheetah and the maze, at the GPU tolerances (90); c. Hopper
# and HalfCheetah at 1, 10, 100 and 1,020 worlds of 1000-step episodes (120); d. a real
# launcher=fleet backend=mjx fleet of Fig 5's 60 Hopper runs, fixed 1000-step episodes (90).
# Exit 0 only if every step passed; a missing package with no wheels fails at once in one line,
# and a skipped test counts as a failure. GPU_CHECK_TINY=1: tiny sizes (the CPU rehearsal).
set -uo pipefail
cd "$(dirname "$0")/.."
PYTHON=${PYTHON:-python3}
WHEELS=${WHEELS:-wheels}
SITE=${SITE:-/tmp/site}
# The one list of what is carried (about 30 MB): what nsbench's mjx steps import that a GPU image
# with JAX, torch, numpy, scipy, pandas, pyarrow, pytest, absl-py, etils and pyyaml lacks; the
# versions that passed together here (mujoco-mjx 3.17.0 beside mujoco 4.0.1).
WHEELS_NEEDED="mujoco==4.0.1 mujoco-core==4.0.1 mujoco-studio==4.0.1 mujoco-mjx==3.17.0 trimesh==5.2.5
gymnasium==1.4.0 farama-notifications==0.0.6 hydra-core==1.3.8 omegaconf==2.3.1 glfw==2.11.1 pyopengl==4.0.0
cloudpickle==3.1.3 hypothesis==6.151.9"

if [ "${1:-}" = download ]; then  # for the GPU machine's Python (3.12 on this workplace's GPU image)
  mkdir -p "$WHEELS"
  # shellcheck disable=SC2086
  $PYTHON -m pip download -q --no-deps --only-binary=:all: --python-version "${NODE_PYTHON:-3.12}" \
    --implementation cp --platform manylinux_2_28_x86_64 --platform manylinux_2_27_x86_64 \
    --platform manylinux_2_17_x86_64 --platform manylinux2014_x86_64 --platform manylinux1_x86_64 \
    -d "$WHEELS" $WHEELS_NEEDED || exit 1
  # hydra's parser runtime is published as a source archive only: a pure-Python wheel built here
  $PYTHON -m pip wheel -q --no-deps -w "$WHEELS" antlr4-python3-runtime==4.9.3 || exit 1
  du -sh "$WHEELS"
  exit 0
fi

OUT=${1:?usage: scripts/gpu_check.sh OUT_DIR (or: scripts/gpu_check.sh download)}
mkdir -p "$OUT"
exec > >(tee -a "$OUT/log.txt") 2>&1
(nvidia-smi || echo "no nvidia-smi") > "$OUT/nvidia-smi.txt" 2>&1

if ! $PYTHON -c "import mujoco, mujoco.mjx, gymnasium, hydra" 2>/dev/null; then
  if ! ls "$WHEELS"/*.whl >/dev/null 2>&1; then
    echo "gpu_check: mujoco, mujoco-mjx, gymnasium or hydra missing and no wheels in $WHEELS/ (scripts/gpu_check.sh download, then carry $WHEELS)"
    exit 3
  fi
  # beside the machine's own packages (its JAX and torch stay as they are), without the index
  $PYTHON -m pip install -q --no-index --no-deps --no-compile --no-cache-dir --upgrade --target "$SITE" "$WHEELS"/*.whl \
    || { echo "gpu_check: installing the wheels from $WHEELS/ failed"; exit 3; }
  export PYTHONPATH="$SITE${PYTHONPATH:+:$PYTHONPATH}"
fi
export PYTHONPATH="$PWD${PYTHONPATH:+:$PYTHONPATH}" PYTHONUNBUFFERED=1 NSBENCH_REQUIRE_MJX=1
$PYTHON -m pip list --format=freeze > "$OUT/versions.txt" 2>/dev/null

# the four steps' limits in seconds (the CPU rehearsal raises them: JAX compiles slowly on a CPU)
read -r LIMIT_VERSIONS LIMIT_PARITY LIMIT_WORLDS LIMIT_FLEET <<< "${GPU_CHECK_LIMITS:-30 90 120 90}"
status=0
step() {  # name, seconds, command...: one step under its limit; a cut-off step says so in one line
  local name=$1 limit=$2; shift 2
  timeout "$limit" "$@"; local rc=$?
  if [ $rc -ne 0 ]; then
    [ $rc -eq 124 ] && echo "{\"step\": \"$name\", \"ok\": false, \"error\": \"cut off after ${limit}s\"}" >> "$OUT/gpu_check.jsonl"
    echo "gpu_check: step $name failed (exit $rc)"; status=1
  fi
  return $rc
}
step versions "$LIMIT_VERSIONS" $PYTHON -m nsbench.bench.gpu_check versions "$OUT" || { echo "gpu_check: stopping: see $OUT/log.txt"; exit 3; }
PARITY=${GPU_CHECK_PARITY:-"hopper or half_cheetah or maze or Hopper or HalfCheetah or PointMaze"}
step parity "$LIMIT_PARITY" $PYTHON -m pytest -p no:cacheprovider -q -rs tests/envs/test_mjx.py -k "$PARITY" \
  --junitxml="$OUT/parity.xml"
$PYTHON - "$OUT" <<'PY'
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
