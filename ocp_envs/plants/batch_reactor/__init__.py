"""Batch reactor (docs/models/batch_reactor.md): model, tasks and the BatchReactor-v0 env."""

from ocp_envs.plants.batch_reactor.model import batch_reactor_model
from ocp_envs.plants.batch_reactor.tasks import max_yield_task

__all__ = ["batch_reactor_model", "max_yield_task"]
