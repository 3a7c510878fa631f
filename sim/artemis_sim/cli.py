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
    scene.add_argument(
        "--records",
        choices=["ktas", "nhamcs2020"],
        default=None,
        help="bind each victim to a real patient record (read from ARTEMIS_DATA_DIR); "
        "the file must then go to var/ or a temporary folder",
    )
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
    if args.records is not None:
        from artemis_sim.records import RecordsUnavailableError, bind_records, check_output_path

        try:
            check_output_path(args.out)
            generated = bind_records(generated, args.records)
        except (RecordsUnavailableError, ValueError) as exc:
            parser.exit(2, f"artemis-sim scene: {exc}\n")
    generated.save(args.out)
    bound = sum(v.record is not None for v in generated.victims)
    print(
        f"wrote {args.out}: {len(generated.victims)} victims ({bound} with records), "
        f"{len(generated.rubble)} rubble boxes"
    )
