"""Generate the synthetic drone-crowd dataset (UP-COUNT layout), a preview sheet or a tracks video.

The command line uses argparse, not Hydra: it is a one-shot tool whose options are generated
from ``dotloc.data.synthetic.SyntheticConfig`` (every field as ``--option-name``), and
training reaches the same fields through Hydra as ``data.synthetic.*``::

    # the quickstart set (512x288, 24/6/6 sequences); reused when already there and unchanged
    python src/make_synthetic.py --root data/synthetic

    # a Full HD / 4K set, another seed, 4 processes, regenerate even if current
    python src/make_synthetic.py --root data/synthetic_4k --preset 4k --seed 1 --workers 4 --force

    # the documentation sheet of samples with their labels drawn
    python src/make_synthetic.py --preview docs/synthetic_samples.png

    # a video of people crossing the centre line, with tracks and crossings CSVs
    python src/make_synthetic.py --video outputs/crossing.mp4 --video-frames 60

    # a flight as a drone records it: flight.mp4 and its DJI-style telemetry flight.SRT
    python src/make_synthetic.py --flight-video data/flight.mp4 --flight-frames 30

Generation is deterministic for a config; ``--workers`` only changes the speed.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
import typing

from dotloc.data.synthetic import (
    SyntheticConfig,
    ensure_synthetic,
    read_manifest,
    render_video,
    write_video,
)
from dotloc.data.synthetic.flight_video import render_flight_video
from dotloc.data.synthetic.flights import flight_config
from dotloc.data.synthetic.preview import make_preview
from dotloc.errors import DotlocError


def _bool(text: str) -> bool:
    if text.lower() in ("1", "true", "yes", "on"):
        return True
    if text.lower() in ("0", "false", "no", "off"):
        return False
    raise argparse.ArgumentTypeError(f"expected true or false, got {text!r}")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser: one option per SyntheticConfig field, plus the actions."""
    parser = argparse.ArgumentParser(
        description=__doc__.split("\n")[0],
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog=__doc__.split("\n", 1)[1],
    )
    parser.add_argument("--root", help="dataset folder to generate (or reuse)")
    parser.add_argument(
        "--workers", type=int, default=0, help="processes (0 = one per CPU, at most 8)"
    )
    parser.add_argument(
        "--force", action="store_true", help="regenerate even when the set is current"
    )
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.add_argument(
        "--preview", metavar="PNG", help="write a sheet of samples with labels drawn"
    )
    parser.add_argument(
        "--video", metavar="MP4", help="write a line-crossing video with tracks CSVs"
    )
    parser.add_argument("--video-frames", type=int, default=60)
    parser.add_argument(
        "--flight-video", metavar="MP4", help="write a flight as an mp4 with its DJI-style .SRT"
    )
    parser.add_argument("--flight-frames", type=int, default=30, help="frames (1 s apart)")
    parser.add_argument("--flight-fps", type=float, default=1.0, help="the video's frame rate")
    parser.add_argument("--video-altitude", type=float, default=50.0)
    parser.add_argument(
        "--video-crossing", type=int, default=12, help="people crossing the centre line"
    )
    group = parser.add_argument_group("dataset options (SyntheticConfig)")
    hints = typing.get_type_hints(SyntheticConfig)
    for f in dataclasses.fields(SyntheticConfig):
        flag = "--" + f.name.replace("_", "-")
        hint = hints[f.name]
        if hint is bool:
            group.add_argument(flag, type=_bool, default=f.default, metavar="BOOL")
        elif hint in (int, float, str):
            group.add_argument(flag, type=hint, default=f.default)
        elif "str" in str(hint):  # lists of style family names, factor:family
            group.add_argument(flag, nargs="*", default=f.default, metavar="FACTOR:FAMILY")
        else:  # the (w, h) / (low, high) pairs
            kind = float if "float" in str(hint) else int
            group.add_argument(flag, type=kind, nargs=2, default=f.default)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    args = build_parser().parse_args(argv)
    if not (args.root or args.preview or args.video or args.flight_video):
        build_parser().print_usage()
        print("make_synthetic.py: give --root, --preview, --video or --flight-video", file=sys.stderr)
        return 2
    try:
        values = {f.name: getattr(args, f.name) for f in dataclasses.fields(SyntheticConfig)}
        config = SyntheticConfig(**values)
        if args.root:
            start = time.perf_counter()
            root = ensure_synthetic(
                args.root, config, workers=args.workers, progress=not args.quiet, force=args.force
            )
            manifest = read_manifest(root)
            frames = sum(manifest["frames"].values())
            heads = sum(manifest["points"].values())
            mean = manifest["count_per_frame"]["mean"]
            seconds = time.perf_counter() - start
            print(
                f"{root}: {frames} frames {manifest['frames']}, {heads} heads, "
                f"mean {mean:.1f} per frame, ready in {seconds:.1f} s"
            )
            stats = {k: [round(v, 4) for v in manifest["stats"][k]] for k in ("mean", "std")}
            print(f"train RGB mean {stats['mean']} std {stats['std']}")
        if args.preview:
            print(f"wrote {make_preview(args.preview, config)}")
        if args.video:
            video = render_video(
                n_frames=args.video_frames,
                preset=config.preset,
                altitude=args.video_altitude,
                n_crossing=args.video_crossing,
                seed=config.seed,
                noise=config.noise,
            )
            paths = write_video(video, args.video)
            print("wrote " + ", ".join(str(p) for p in paths))
        if args.flight_video:
            flight = flight_config(1, seed=config.seed, preset=config.preset)
            paths = render_flight_video(flight, 1, args.flight_frames, args.flight_video, args.flight_fps)
            print("wrote " + ", ".join(str(p) for p in paths))
    except DotlocError as err:  # bad input: status 2, as every dotloc program
        print(f"make_synthetic.py: {err}", file=sys.stderr)
        return 2
    except OSError as err:  # the user's path: unwritable, full, a file where a folder goes
        where = err.filename or args.root or args.preview or args.video or args.flight_video
        print(
            f"make_synthetic.py: cannot write {where}: {err.strerror or err}. Give a folder you "
            f"can write to, on a disk with free space.",
            file=sys.stderr,
        )
        return 2
    return 0


def run() -> None:
    """The console entry point (``dotloc-make-synthetic``): :func:`main` with ``sys.argv``."""
    sys.exit(main())
