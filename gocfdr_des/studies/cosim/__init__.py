"""The cosim study kind: FDR episodes co-simulated with MuJoCo."""
