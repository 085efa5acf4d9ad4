"""Jacobson-Lele path-constrained problem (companion problem; no env).

A test case for path constraints in the optimal-control baselines
(docs/models/batch_reactor.md §Jacobson-Lele problem).
"""

from ocp_envs.plants.jacobson_lele.model import jacobson_lele_model, jacobson_lele_problem

__all__ = ["jacobson_lele_model", "jacobson_lele_problem"]
