"""``copy.deepcopy`` and ``pickle`` of envs that hold objects which cannot be pickled.

An env of the project holds, next to its state, what its constructor built and never changes:
the :class:`~ocp_envs.core.task.Problem` (CasADi SX expressions, Python callables of the task),
the simulator, a robot's CasADi model, the ``mujoco`` module. CasADi SX objects pickle only
inside a ``casadi.global_pickle_context`` (and then lose their link to the symbols they depend
on) and local functions do not pickle at all, so :class:`Copyable` splits an env in two:

- the *shared* attributes (``_shared_attributes``): a deep copy shares them with the original
  (they are immutable once built); pickling stores the constructor's arguments instead, and
  unpickling runs the constructor again on them;
- everything else is the env's state and is deep-copied or pickled as usual: arrays, random
  generators, signals, compiled CasADi functions with their bound buffers
  (:class:`~ocp_envs.core.fastfun.FastFunction` rebinds them), MuJoCo's ``MjModel`` and
  ``MjData``.

Attributes named in ``_dropped_attributes`` (renderers, figures) are neither copied nor pickled;
the copy starts with ``None`` and recreates them when it needs them. A subclass finishes the
restoration in :meth:`Copyable._restore`. A copy (or an unpickled env) continues bit-identically
to the original: same observations, rewards and infos for the same actions.

Pickling needs constructor arguments that pickle: those of the registered envs do (numbers,
booleans, tuples); an :class:`~ocp_envs.core.env.OCPEnv` built from a ``Problem`` object deep-copies
but refuses to pickle with a ``TypeError`` that says so.
"""

from __future__ import annotations

import pickle
from typing import Any, ClassVar


class _Shared:
    """The constructor's arguments and the shared attributes of one env.

    ``copy.deepcopy`` returns the object itself (what it holds is immutable); ``pickle`` keeps the
    arguments only, so that unpickling rebuilds the attributes with the constructor."""

    __slots__ = ("args", "kwargs", "objects")

    def __init__(
        self, args: tuple[Any, ...], kwargs: dict[str, Any], objects: dict[str, Any] | None
    ):
        self.args = args
        self.kwargs = kwargs
        self.objects = objects

    def __deepcopy__(self, memo: dict[int, Any]) -> _Shared:
        return self

    def __reduce__(self) -> tuple[Any, ...]:
        try:
            pickle.dumps((self.args, self.kwargs))
        except Exception as e:
            raise TypeError(
                "this env does not pickle: the arguments it was constructed with do not (e.g. a "
                "Problem, whose CasADi expressions and task functions cannot be pickled); an env "
                "made by gym.make(env_id, ...) pickles, and copy.deepcopy works for both"
            ) from e
        return (_Shared, (self.args, self.kwargs, None))


class Copyable:
    """Mixin: deep copies share the attributes named in ``_shared_attributes`` and unpickling
    rebuilds them with the constructor (see the module docstring). Put it first in the bases."""

    _shared_attributes: ClassVar[frozenset[str]] = frozenset()
    """Built by the constructor and never changed (or only replaced, never mutated) afterwards."""
    _dropped_attributes: ClassVar[frozenset[str]] = frozenset()
    """Neither copied nor pickled; ``None`` in the copy, recreated lazily."""

    def __new__(cls, *args: Any, **kwargs: Any) -> Any:
        self = super().__new__(cls)
        # the constructor's arguments, to rebuild the shared attributes when unpickled
        self._init_arguments = (args, kwargs)
        return self

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        args, kwargs = state.pop("_init_arguments")
        shared = {k: state.pop(k) for k in self._shared_attributes if k in state}
        for k in self._dropped_attributes:
            state.pop(k, None)
        state["_init_arguments"] = _Shared(args, kwargs, shared)
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        state = dict(state)
        shared: _Shared = state.pop("_init_arguments")
        rebuilt = shared.objects is None
        if rebuilt:  # unpickled: the constructor builds the shared attributes again
            self.__init__(*shared.args, **shared.kwargs)
            objects = {k: self.__dict__[k] for k in self._shared_attributes if k in self.__dict__}
        else:  # a deep copy: the original's
            objects = shared.objects
        self.__dict__.update(objects)
        self.__dict__.update(state)
        self.__dict__.update(dict.fromkeys(self._dropped_attributes))
        self._init_arguments = (shared.args, shared.kwargs)
        self._restore(rebuilt)

    def _restore(self, rebuilt: bool) -> None:
        """Finish :meth:`__setstate__` (``rebuilt``: the shared attributes are new ones)."""
