"""The fdr study kind: FDR time of frameworks in the DES."""
