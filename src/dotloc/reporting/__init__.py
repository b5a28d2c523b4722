"""Plots, overlays and tables for runs and evaluations."""
