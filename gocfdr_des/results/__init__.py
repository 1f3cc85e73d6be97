"""Result records and the on-disk results of a run (no simulation code here)."""
