"""Tests that start a real local Dask cluster (2 workers on loopback)."""
