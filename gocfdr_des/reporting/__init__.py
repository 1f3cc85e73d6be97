"""Tables, figures and reports, built from saved results only."""
