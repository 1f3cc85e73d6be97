# GoC's task-level recovery from the recovery SLM's own commands (paper Sec. IV-D/IV-E): the
# LoRA adapter of models/slm (SmolLM2-135M-Instruct, distilled from the symbolic teacher)
# answers GoC's prompt on the 3D-SG at each stop, and its command runs in physics; an
# answer the twin's check rejects executes nothing, so the fault re-opens (no teacher:
# fdr.goc.teacher names none). Each point is paired with the teacher's row on the same episodes
# (cosim.recovery_model: null, the symbolic replanner on the physics state), the reference.
#
# GoC's checks run on the scene graph with the trained scene-graph network's measured error
# rates (models/perception/accuracy.json, per fault state: the statistical abstraction of
# the pipeline, validated against it in cosim_perception_validation), and its false alarms
# act: each stops the robot, asks the recovery model and resumes.
#
# The edge time of every call is the inference cost model of fdr.goc.task_model, the paper's
# Llama-3.2-1B on the paper's 4 x A100 (fdr_frameworks.yaml); the SLM's wall time on this
# machine is recorded beside it (episode timing), never in the result tables.
#
# It runs the model, so `make reports` leaves it out: `make slm-loop` writes the committed
# reports/paper/cosim_task_level_slm (minutes on 2 cores; GOCFDR_SLM_ENGINE picks the
# engine, ct2-int8 by default).
base: cosim_task_level.yaml
name: cosim_task_level_slm
description: >-
  MuJoCo co-simulation of task-level faults with GoC's recovery commands from the LoRA
  recovery SLM, beside the symbolic teacher on the same episodes.
cosim:
  render: {episodes: 0}
  perception_noise: {from_accuracy: ../../models/perception/accuracy.json}
report:
  claims: own                     # CLAIMS.md's own-system column for the task-level gaps
  claims_variant: goc + LoRA SLM  # GoC's rows; the baselines come from cosim_task_level
  provenance:
    recovery_commands: "measured: the LoRA SmolLM2-135M adapter's own commands (models/slm, ct2-int8)"
    perception: "measured: GoC's checks see the scene graph with the trained network's error rates; its recovery prompt carries the 3D-SG of the physics state"
    detection: "measured: GoC's checks on the scene graph with the trained network's per-relation error rates (models/perception/accuracy.json), false alarms acting"
sweep:
  grid:
    fdr.task: [workpiece_sorting, grocery_packing, parcel_palletising]
  zip:
    cosim.recovery_model: [null, smollm2-135m-recovery]
    fdr.variant: [goc + teacher, goc + LoRA SLM]
