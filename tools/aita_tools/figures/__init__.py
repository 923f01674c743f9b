"""Figures; matplotlib is imported here only, with the non-interactive Agg backend."""
