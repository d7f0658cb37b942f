"""``bipedlab robots``: the robots bipedlab can simulate."""

from __future__ import annotations

import argparse
import json


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``robots`` sub-command."""
    p = sub.add_parser("robots", help="list the robots with mass, height, DOF and sensors")
    p.add_argument("--json", action="store_true", help="print a JSON list")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from bipedlab.robots import get_robot, list_robots

    rows = [get_robot(n).summary() for n in list_robots()]
    if args.json:
        print(json.dumps(rows))
        return 0
    for r in rows:
        print(
            f"{r['name']:<10} {r['mass_kg']:6.2f} kg  {r['height_m']:5.3f} m  {r['dof']} DOF  "
            f"sensors: {', '.join(r['sensors'])}"
        )
    return 0
