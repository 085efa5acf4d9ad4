"""Jacobson-Lele path-constrained problem (MODELS.md §1, companion problem; no env).

A test case for path constraints in the optimal-control baselines.
"""

from ocp_envs.plants.jacobson_lele.model import jacobson_lele_model, jacobson_lele_problem

__all__ = ["jacobson_lele_model", "jacobson_lele_problem"]
