#!/usr/bin/env bash
# Build a wheel of this repository, install it into a fresh virtual environment outside the
# repository, and run the installed `favbot-rl policies`, `demo`, `sweep` and `evaluate` from another
# folder: the package must carry everything they need (configs, CNN weights, policies).
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$(pwd)
work=$(mktemp -d)
trap 'rm -rf "$work" "$repo/build"' EXIT
.venv/bin/python -m pip wheel --quiet --no-deps --wheel-dir "$work/dist" .
python3 -m venv "$work/env"
"$work/env/bin/python" -m pip install --quiet --upgrade pip
"$work/env/bin/python" -m pip install --quiet torch==2.13.0
"$work/env/bin/python" -m pip install --quiet "$work"/dist/favbot_rl-*.whl
cd "$work"
mkdir elsewhere && cd elsewhere
where=$("$work/env/bin/python" -c "import favbot_rl; print(favbot_rl.__file__)")
case "$where" in "$repo"*) echo "wheel check: imported the repository, not the wheel ($where)"; exit 1;; esac
JAX_PLATFORMS=cpu "$work/env/bin/favbot-rl" policies
JAX_PLATFORMS=cpu "$work/env/bin/favbot-rl" demo --out demo_out --episodes 20
test -s demo_out/metrics.json
JAX_PLATFORMS=cpu "$work/env/bin/favbot-rl" sweep --out sweep_out --trials 1
test -s sweep_out/sweep.json
JAX_PLATFORMS=cpu "$work/env/bin/favbot-rl" evaluate --controller table --actuation set1 --episodes 5 --out eval_out
test -s eval_out/metrics.json
echo "wheel check: installed wheel ran policies, demo, sweep and evaluate from $(pwd)"
