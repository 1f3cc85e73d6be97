"""The study kinds (latency, fdr, cosim), their registry, the one run skeleton and the executors."""
