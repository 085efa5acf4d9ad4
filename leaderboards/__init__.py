"""Evaluation of controllers on the envs' fixed evaluation seeds, and the reports built on it."""
