"""The file names of a run directory, defined once for the writers and the report readers."""

from __future__ import annotations

# every kind
MANIFEST_JSON = "manifest.json"
SCENARIO_JSON = "scenario.resolved.json"
REFERENCE_JSON = "reference.json"
THRESHOLDS_JSON = "thresholds.json"
BREAKDOWN_CSV = "breakdown.csv"
REPORT_MD = "report.md"
POINTS_DIR = "points"
POINT_SUFFIX = ".parquet"  # a point file in POINTS_DIR
TEMP_SUFFIX = ".tmp"  # a file being written, renamed into place when complete

# latency (detection latency sweeps)
SUMMARY_CSV = "summary.csv"
PER_UE_CSV = "per_ue.csv"
ONLINE_CSV = "online.csv"
WINDOWS_CSV = "online_windows.csv"
TRACE_CSV = "trace.csv"
SAMPLES_PARQUET = "samples.parquet"
FRAMES_CSV = "frames.csv"
CURVES_CSV = "curves.csv"
LINK_BUDGET_CSV = "link_budget.csv"
BREAKDOWN_MD = "breakdown.md"
BREAKDOWN_TEX = "breakdown.tex"
COMPARISON_CSV = "comparison.csv"
LATENCY_PNG = "detection_latency_vs_bandwidth.png"
CDF_PNG = "detection_latency_cdf.png"
DEADLINE_PNG = "deadline_miss_vs_bandwidth.png"
ONLINE_PNG = "online_timeline.png"
SCHEME_MAP_PNG = "scheme_by_configuration.png"

# fdr (FDR time in the DES)
FDR_SUMMARY_CSV = "fdr_summary.csv"
FDR_CALLS_CSV = "fdr_calls.csv"
FDR_COMPARISON_CSV = "fdr_comparison.csv"
FDR_SAMPLES_PARQUET = "fdr_samples.parquet"
FDR_TRACE_CSV = "fdr_trace.csv"
FDR_BACKGROUND_CSV = "fdr_background.csv"
FDR_MD = "fdr_breakdown.md"
FDR_TEX = "fdr_breakdown.tex"
FDR_BREAKDOWN_PNG = "fdr_breakdown.png"
FDR_GANTT_PNG = "fdr_gantt.png"

# cosim (MuJoCo co-simulation)
COSIM_EPISODES_CSV = "cosim_episodes.csv"
COSIM_SUMMARY_CSV = "cosim_summary.csv"
COSIM_STAGES_CSV = "cosim_stages.csv"
COSIM_PNG = "cosim_success_fdr.png"
MEDIA_DIR = "media"
MOTION_DURATIONS_DIR = "motion_durations"  # measured t_exe files + index.csv
RECONCILIATION_CSV = "reconciliation.csv"  # the FDR DES beside the co-simulation
CAPACITY_CSV = "capacity.csv"  # a factory run: per point, p95 FDR time and deadline misses
CAPACITY_LINE_CSV = "capacity_line.csv"  # the largest factory meeting the deadline
CAPACITY_PNG = "capacity.png"

# sensitivity (a scenario with a ``sensitivity:`` section)
SENSITIVITY_CSV = "sensitivity.csv"
SENSITIVITY_OUTPUTS_CSV = "sensitivity_outputs.csv"
SENSITIVITY_EVALUATIONS_CSV = "sensitivity_evaluations.csv"
SENSITIVITY_INPUTS_CSV = "sensitivity_inputs.csv"
SENSITIVITY_JSON = "sensitivity.json"


def tornado_png(index: int) -> str:
    """The tornado plot of the ``index``-th output (in ``sensitivity_outputs.csv`` order)."""
    return f"tornado_{index:02d}.png"
