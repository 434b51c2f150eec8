"""Demonstrations: the learned vector of section V, loading bags into arrays, export."""
