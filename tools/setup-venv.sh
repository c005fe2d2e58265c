#!/usr/bin/env bash
# Creates tools/.venv with the reference tools (python-control, scipy) used to generate fixtures and peer benchmarks.
set -euo pipefail
cd "$(dirname "$0")"
python3 -m venv .venv
.venv/bin/pip install -q -r requirements.txt
echo "ok: tools/.venv"
