"""The latency study kind: detection latency sweeps over the DES."""
