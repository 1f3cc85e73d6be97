#!/usr/bin/env bash
# Regenerate every shipped scenario's report into OUT with the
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
# the same batch as make reports (cheapest first), into OUT/<group>/<name>/
# (not the scenarios with the recovery SLM in the loop, those naming cosim.recovery_model:
# make slm-loop)
scenarios=()
for f in scenarios/paper/*.yaml scenarios/examples/*.yaml; do
  grep -q recovery_model "$f" || scenarios+=("$f")
done
PYTHONPATH="$PWD${PYTHONPATH:+:$PYTHONPATH}" "$py" -m gocfdr_des batch \
  "${scenarios[@]}" --out-root "$out" --force
if [ -n "$ref" ]; then
  "$py" scripts/diff_reports.py "$ref" "$out"
fi
