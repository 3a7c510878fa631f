"""`artemis-sim`: make seeded MCI scene files."""

import argparse
from pathlib import Path

from artemis_sim import demo
from artemis_sim.scene import generate_scene


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="artemis-sim", description="ARTEMIS simulation tools.")
    commands = parser.add_subparsers(dest="command", required=True)
    scene = commands.add_parser("scene", help="write a seeded MCI scene as JSON")
    scene.add_argument("--seed", type=int, default=1)
    scene.add_argument("--victims", type=int, default=10)
    scene.add_argument("--size", type=float, default=40.0, help="site width and height in metres")
    scene.add_argument("--rubble", type=int, default=25, help="number of rubble boxes")
    scene.add_argument("--out", type=Path, required=True)
    commands.add_parser(
        "world", help="run the simulated site (see `artemis-sim world --help`)", add_help=False
    )
    commands.add_parser(
        "score", help="score a run against its scene (see `artemis-sim score --help`)", add_help=False
    )
    commands.add_parser(
        "demo", help="run the whole system on this machine (see `artemis-sim demo --help`)", add_help=False
    )
    args, rest = parser.parse_known_args(argv)
    if args.command == "demo":
        raise SystemExit(demo.main(rest))
    if args.command == "score":
        from artemis_sim import score_cli

        raise SystemExit(score_cli.main(rest))
    if args.command == "world":
        from artemis_sim import world_cli  # MuJoCo loads only when a world is run

        raise SystemExit(world_cli.main(rest))
    parser.parse_args(argv)
    generated = generate_scene(args.seed, args.victims, args.size, args.size, args.rubble)
    generated.save(args.out)
    print(f"wrote {args.out}: {len(generated.victims)} victims, {len(generated.rubble)} rubble boxes")
