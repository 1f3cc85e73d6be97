"""Sensitivity analyses of a scenario's outputs to its uncertain inputs."""
