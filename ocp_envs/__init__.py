"""ocp-envs: Gymnasium benchmarks of industrial optimal-control problems.

``import ocp_envs`` registers every env with Gymnasium, then ``gym.make("ocp_envs/<Name>-v0")``.
Nothing is solved or compiled at import; each env builds its CasADi functions when created.
"""

from ocp_envs.registry import ENVS, register_all

__version__ = "0.1.0"

register_all()

__all__ = ["ENVS", "__version__", "register_all"]
