"""Benchmarks (``gocfdr bench``): the DES, the fading cell, sweeps and the co-simulation, each
against a bare model of the same shape, measured side by side in one run."""
