#!/usr/bin/env bash
# backend=mjx on a GPU node: the parity and fleet tests on the GPU, then the GPU bench; prints the
# card's name. Under 8 minutes on one H100-class GPU (compilation included).
#
#   scripts/gpu_check.sh download   on a machine with the package index: the wheels a GPU node
#                                   without internet lacks (mujoco, mujoco-mjx, gymnasium, hydra,
#                                   ...; not JAX or torch, which such nodes have) into wheels/
#   scripts/gpu_check.sh            on the GPU node: install from wheels/ if it is there, run
#
# Environment: PYTHON (default python3), WHEELS (default wheels), FLEETS and HORIZON for the bench
# (default 1,10,100 and 1000), TESTS_TIMEOUT and BENCH_TIMEOUT in seconds (default 240 and 300).
set -euo pipefail
cd "$(dirname "$0")/.."
PYTHON=${PYTHON:-python3}
WHEELS=${WHEELS:-wheels}
SITE=${SITE:-/tmp/site}
# What nsbench's mjx tests and bench import that a GPU image with JAX, torch, numpy, scipy,
# pandas, pyarrow, pytest, hypothesis, absl-py, etils, cloudpickle and pyyaml lacks (rerun-sdk is
# left out: the check records nothing). About 30 MB.
NEEDS="mujoco==4.0.1 mujoco-core==4.0.1 mujoco-studio==4.0.1 mujoco-mjx==3.17.0 trimesh==5.2.5 gymnasium==1.4.0
farama-notifications==0.0.6 hydra-core==1.3.8 omegaconf==2.3.1 glfw==2.11.1 pyopengl==3.1.10"  # the versions tested here

if [ "${1:-}" = download ]; then  # for the node's Python (3.12 on this workplace's GPU image)
  mkdir -p "$WHEELS"
  # shellcheck disable=SC2086
  $PYTHON -m pip download -q --no-deps --only-binary=:all: --python-version "${NODE_PYTHON:-3.12}" \
    --implementation cp --platform manylinux_2_28_x86_64 --platform manylinux_2_27_x86_64 \
    --platform manylinux_2_17_x86_64 --platform manylinux2014_x86_64 --platform manylinux1_x86_64 \
    -d "$WHEELS" $NEEDS
  # hydra's parser runtime is published as a source archive only: a pure-Python wheel built here
  $PYTHON -m pip wheel -q --no-deps -w "$WHEELS" antlr4-python3-runtime==4.9.3
  du -sh "$WHEELS"
  exit 0
fi

echo "# GPU: $(nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader 2>/dev/null || echo 'no nvidia-smi')"
if [ -d "$WHEELS" ] && ls "$WHEELS"/*.whl >/dev/null 2>&1; then
  # beside the node's own packages (its JAX and torch stay as they are), without the index
  $PYTHON -m pip install -q --no-index --no-deps --no-compile --no-cache-dir --upgrade --target "$SITE" "$WHEELS"/*.whl
  export PYTHONPATH="$SITE${PYTHONPATH:+:$PYTHONPATH}"
fi
export PYTHONPATH="$PWD${PYTHONPATH:+:$PYTHONPATH}"
$PYTHON -c "import jax; print('# JAX', jax.__version__, jax.default_backend(), jax.devices())"
mkdir -p results/bench-gpu
status=0
timeout "${TESTS_TIMEOUT:-240}" $PYTHON -m pytest -p no:cacheprovider -q tests/envs/test_mjx.py \
  tests/test_fleet.py::test_on_mjx_a_run_in_a_fleet_matches_the_same_run_alone_on_mjx || status=$?
timeout "${BENCH_TIMEOUT:-300}" $PYTHON -m nsbench.bench --parts mjx --fleets "${FLEETS:-1,10,100}" \
  --horizon "${HORIZON:-1000}" --repeats 3 --out results/bench-gpu || status=$?
echo "# gpu_check: exit $status; the table is in results/bench-gpu/mjx.json"
exit $status
