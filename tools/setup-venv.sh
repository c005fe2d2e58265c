#!/usr/bin/env bash
# Creates tools/.venv with the reference tools (python-control, scipy) used to generate fixtures and peer benchmarks.
# Extra requirement sets are named as arguments: `tools/setup-venv.sh mpc` also installs tools/requirements-mpc.txt
# (`all`: every tools/requirements-*.txt).
set -euo pipefail
cd "$(dirname "$0")"
python3 -m venv .venv
.venv/bin/pip install -q -r requirements.txt
extras=()
for name in "$@"; do
  if [ "$name" = all ]; then
    extras+=(requirements-*.txt)
  elif [ -f "requirements-$name.txt" ]; then
    extras+=("requirements-$name.txt")
  else
    echo "no tools/requirements-$name.txt" >&2
    exit 1
  fi
done
for req in "${extras[@]+"${extras[@]}"}"; do
  .venv/bin/pip install -q -r "$req"
  echo "ok: $req"
done
echo "ok: tools/.venv"
