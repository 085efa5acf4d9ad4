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


def _cmd_leaderboard(args: argparse.Namespace) -> int:
    from leaderboards.quick import main as quick

    return quick(episodes=args.episodes, env_ids=args.env)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="ocp-envs", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("list", help="print every registered env")
    p.set_defaults(func=_cmd_list)
    p = sub.add_parser("leaderboard", help="evaluate the reference policies on every env")
    p.add_argument("--episodes", type=int, default=10, help="evaluation episodes per entry")
    p.add_argument("--env", action="append", help="env id (repeatable; default: all)")
    p.set_defaults(func=_cmd_leaderboard)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except ValueError as exc:
        print(f"ocp-envs: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
