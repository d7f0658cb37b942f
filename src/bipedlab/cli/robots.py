"""``bipedlab robots``: the robots bipedlab can simulate, and their measured plant."""

from __future__ import annotations

import argparse
import json

from bipedlab.cli import robots_check
from bipedlab.cli._args import nonempty_path_str


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``robots`` sub-command (and ``robots characterise``, ``robots check``)."""
    p = sub.add_parser("robots", help="list the robots with mass, height, DOF and sensors")
    p.add_argument("--json", action="store_true", help="print a JSON list")
    p.set_defaults(func=_run)
    acts = p.add_subparsers(dest="action")
    c = acts.add_parser(
        "characterise",
        help="measure a robot's plant: joint steps and bandwidth, body vertical mode, leg "
        "stiffness, sole drops, friction",
    )
    c.add_argument("robot", help="robot name (see `bipedlab robots`) or a robot file ROBOT.toml")
    c.add_argument(
        "--drive",
        default="ideal",
        help="joint drives: ideal (default; rigid contact) or geared (compliant contact); "
        "a robot file: ideal only (its MJCF's actuators and contacts)",
    )
    c.add_argument(
        "--out",
        type=nonempty_path_str,
        default=None,
        help="folder for characterise.json and the figures",
    )
    c.add_argument("--json", action="store_true", help="print one JSON object")
    c.set_defaults(func=_characterise)
    robots_check.register(acts)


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


def _characterise(args: argparse.Namespace) -> int:
    import os

    from bipedlab._errors import ParameterError
    from bipedlab.robots import get_robot
    from bipedlab.robots._drives import check_drive
    from bipedlab.sim._user_sim import is_robot_file
    from bipedlab.sim.characterise import characterise, write_figures

    robot = args.robot
    if is_robot_file(robot):
        from bipedlab.robots._user_robot import load_user_robot

        check_drive(args.drive)
        if args.drive != "ideal":
            raise ParameterError(
                "--drive", "ideal for a robot file (its MJCF's actuators)", args.drive
            )
        robot = load_user_robot(robot)  # a bad file: its problems, exit 2
    else:
        get_robot(robot)  # unknown robot: one line, exit 2
        check_drive(args.drive)
    res = characterise(robot, drive=args.drive)
    out = {k: v for k, v in res.items() if not k.startswith("_")}
    if args.out:
        os.makedirs(args.out, exist_ok=True)
        path = os.path.join(args.out, "characterise.json")
        with open(path, "w") as fh:
            json.dump(out, fh, indent=1)
        out["figures"] = write_figures(res, args.out)
        out["json"] = path
    if args.json:
        print(json.dumps(out))
        return 0
    print(
        f"{out['robot']}, {out['drive']} drive, {out['contact']} contact, mu {out['friction_mu']:g}"
    )
    bw = ", ".join(f"{j} {v:.1f}" for j, v in out["joint_bandwidth_hz"].items())
    print(f"  joint bandwidth [Hz]: {bw}")
    print(
        f"  body vertical mode: {out['body_vertical_freq_hz']:.1f} Hz, damping ratio "
        f"{out['body_vertical_damping_ratio']:.2f}; leg stiffness "
        f"{out['leg_stiffness_N_per_m']:.3g} N/m"
    )
    drops = ", ".join(
        f"{h}: e {out['drop_restitution'][h]:.2f}, {out['drop_peak_force_N'][h]:.0f} N, "
        f"{out['drop_bounces'][h]} bounces"
        for h in out["drop_restitution"]
    )
    print(f"  sole drop: {drops}")
    print(
        f"  friction: slip at {out['friction_slip_ratio']:.3f} x N, torsional limit "
        f"{out['torsional_limit_Nm']:.3g} N m"
    )
    if args.out:
        print(f"  written: {out['json']}, {', '.join(out['figures'])}")
    return 0
