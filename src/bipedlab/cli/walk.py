"""``bipedlab walk``: closed-loop walking of a robot in MuJoCo."""

from __future__ import annotations

import argparse
import json

from bipedlab.cli._args import nonempty_path


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``walk`` sub-command."""
    p = sub.add_parser("walk", help="walk a robot on flat ground in MuJoCo (closed loop)")
    p.add_argument(
        "--robot",
        required=True,
        help="robot name (see `bipedlab robots`) or a robot file ROBOT.toml (docs/robot_files.md)",
    )
    p.add_argument("--steps", type=int, default=20, help="number of steps (default 20)")
    p.add_argument(
        "--pattern",
        choices=("lipm", "preview"),
        default="preview",
        help="CoM pattern generator (default preview)",
    )
    p.add_argument(
        "--out", type=nonempty_path, default=None, help="folder for log.parquet, plots and video"
    )
    p.add_argument("--video", action="store_true", help="render walk.mp4 into --out")
    p.add_argument("--no-noise", action="store_true", help="turn sensor noise off")
    p.add_argument("--seed", type=int, default=0, help="noise seed (default 0)")
    p.add_argument("--servo-delay", type=float, default=0.0, help="servo delay [s] (default 0)")
    p.add_argument(
        "--drive",
        default="ideal",
        help="joint drives: ideal (default, PD position servos), geared (two-mass geared "
        "drives, with the compliant sole contact) or robot (as the robot description selects)",
    )
    p.add_argument(
        "--friction",
        type=float,
        default=None,
        help="sole-floor friction coefficient (default: the robot's)",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from bipedlab.sim import SimOptions, walk

    opts = SimOptions(
        noise=not args.no_noise,
        seed=args.seed,
        servo_delay_s=args.servo_delay,
        drive=args.drive,
        friction=args.friction,
    )
    res = walk(
        args.robot,
        steps=args.steps,
        pattern=args.pattern,
        out_dir=args.out,
        video=args.video,
        options=opts,
    )
    s = res.summary()
    if args.json:
        print(json.dumps(s))
    else:
        state = "FELL" if res.fell else "ok"
        print(
            f"{s['robot']}: {state}, {s['steps_done']}/{s['steps_planned']} steps, "
            f"{s['distance_m']:.3f} m, ZMP inside {100 * s['zmp_inside_ratio']:.1f} %, "
            f"{s['realtime_factor']:.1f}x real time"
        )
        if s["log"]:
            print(f"log: {s['log']}")
        if s["video"]:
            print(f"video: {s['video']}")
    if res.video_message:
        print(res.video_message)
    return 0
