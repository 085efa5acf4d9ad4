"""The plants of the benchmark, one sub-package each: ``model.py`` (the CasADi plant),
``tasks.py`` (what is asked of it) and ``env.py`` (the Gymnasium envs)."""
