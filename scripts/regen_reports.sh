#!/usr/bin/env bash
# Regenerate every shipped scenario's report into OUT (default: a fresh temp dir) with the
# checkout's own package, then (optionally) compare against a second directory:
#   scripts/regen_reports.sh OUT              regenerate only
#   scripts/regen_reports.sh OUT REFERENCE    regenerate, then scripts/diff_reports.py
# PYTHON selects the interpreter (default .venv/bin/python).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:?usage: regen_reports.sh OUT [REFERENCE]}
ref=${2:-}
py=${PYTHON:-.venv/bin/python}
export MPLBACKEND=Agg MUJOCO_GL=${MUJOCO_GL:-egl}
mkdir -p "$out"
for group in paper examples; do
  for f in scenarios/$group/*.yaml; do
    name=$(basename "$f" .yaml)
    echo "== $group/$name"
    PYTHONPATH="$PWD${PYTHONPATH:+:$PYTHONPATH}" "$py" -m gocfdr_des run "$f" \
      --out "$out/$group/$name" --quiet
  done
done
if [ -n "$ref" ]; then
  "$py" scripts/diff_reports.py "$ref" "$out"
fi
