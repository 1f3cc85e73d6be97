#!/usr/bin/env bash
# models/slm/ from the outputs of `make slm-model`'s steps: the distilled adapter (shipped),
# the fine-tuned one under finetuned/, the distillation log, both evaluations with their
# reports, this adapter's reference answers on test, the representation study's figures and
# the student's rows of every split.
# Usage: scripts/assemble_slm.sh RUNS DEST   (RUNS holds data/ sft/ distill/ eval_*/
# representations/)
set -euo pipefail
runs=${1:?usage: assemble_slm.sh RUNS DEST}
dest=${2:?usage: assemble_slm.sh RUNS DEST}
mkdir -p "$dest/finetuned" "$dest/data"
cp "$runs"/distill/adapter/adapter_config.json "$runs"/distill/adapter/adapter_model.safetensors "$dest/"
cp "$runs"/distill/distill_log.json "$dest/"
cp "$runs"/sft/adapter/adapter_config.json "$runs"/sft/adapter/adapter_model.safetensors "$dest/finetuned/"
cp "$runs"/sft/summary.json "$runs"/sft/loss.csv "$runs"/sft/loss.png "$dest/finetuned/"
for split in test test_unseen; do
  cp "$runs/eval_$split/results.json" "$dest/eval_$split.json"
  cp "$runs/eval_$split/report.md" "$dest/EVAL_$split.md"
done
cp "$runs"/eval_test/reference_distilled.jsonl "$dest/eval_answers.jsonl"
cp "$runs"/eval_test/reference_finetuned.jsonl "$dest/finetuned/eval_answers.jsonl"
cp "$runs"/data/student/*.jsonl "$runs"/data/student/manifest.json "$dest/data/"
cp "$runs"/representations/representations.json "$dest/"
