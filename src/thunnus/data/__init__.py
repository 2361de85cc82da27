"""Packaged data files of thunnus (body outline, default parameters, scenarios)."""
