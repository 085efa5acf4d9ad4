"""The ``ocp-envs`` command line: ``list`` the envs, run the ``leaderboard``."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence


def _cmd_list(args: argparse.Namespace) -> int:
    import gymnasium as gym

    from ocp_envs.registry import ENVS

    rows = []
    for info in ENVS:
        env = gym.make(info.id)
        rows.append(
            (
                info.id,
                str(env.action_space.shape[0]),
                str(env.observation_space.shape[0]),
                info.reference,
                info.summary,
            )
        )
        env.close()
    header = ("env id", "act", "obs", "reference value", "description")
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(4)]
    for r in [header, *rows]:
        print("  ".join(c.ljust(w) for c, w in zip(r[:4], widths, strict=True)) + "  " + r[4])
    return 0


def parse_env_args(pairs: Sequence[str] | None) -> dict:
    """``["n_steps=100", "p1=1.2"]`` -> ``{"n_steps": 100, "p1": 1.2}`` (values read as JSON
    where they parse, else kept as strings)."""
    import json

    out = {}
    for pair in pairs or []:
        key, sep, value = pair.partition("=")
        if not sep or not key.isidentifier():
            raise ValueError(f"--arg {pair!r} must look like name=value (e.g. n_steps=100)")
        try:
            out[key] = json.loads(value)
        except ValueError:
            out[key] = value
    return out


def _cmd_solve(args: argparse.Namespace) -> int:
    from baselines.certified import cache_dir, certified_reference

    kwargs = parse_env_args(args.arg)
    ref = certified_reference(
        args.env_id, use_cache=not args.no_cache, solver=args.solver, **kwargs
    )
    print(ref)
    if not args.no_cache and ref.success:
        print(f"cached in {cache_dir()}")
    return 0 if ref.success else 1


def _cmd_leaderboard(args: argparse.Namespace) -> int:
    from leaderboards.quick import main as quick

    return quick(episodes=args.episodes, env_ids=args.env)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="ocp-envs", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("list", help="print every registered env")
    p.set_defaults(func=_cmd_list)
    p = sub.add_parser("solve", help="compute (or read from the cache) an env's certified optimum")
    p.add_argument("env_id", help="e.g. ocp_envs/BatchReactor-v0")
    p.add_argument(
        "--arg",
        action="append",
        metavar="NAME=VALUE",
        help="env argument (repeatable), e.g. --arg n_steps=100",
    )
    p.add_argument("--solver", default="ipopt", help="NLP solver (ipopt, fatrop, sqp-qrqp, ...)")
    p.add_argument("--no-cache", action="store_true", help="recompute, do not read or write")
    p.set_defaults(func=_cmd_solve)
    p = sub.add_parser("leaderboard", help="evaluate the reference policies on every env")
    p.add_argument("--episodes", type=int, default=10, help="evaluation episodes per entry")
    p.add_argument("--env", action="append", help="env id (repeatable; default: all)")
    p.set_defaults(func=_cmd_leaderboard)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except (ValueError, TypeError) as exc:
        print(f"ocp-envs: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
