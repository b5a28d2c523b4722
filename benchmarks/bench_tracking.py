"""Tracking benchmarks: tracker speed at 1,000 people per frame, and the tracker ablation.

``speed``: dotloc's tracker on synthetic crowds of ``--people`` points per frame walking
under a drifting camera (positions jittered, a few misses and false detections): the median
milliseconds per frame of ``Tracker.update`` without camera-motion compensation (association
and state update), of the phase-correlation estimate on one ``--width`` x ``--height`` frame,
and, with ``--network``, of the Dot network (Pixel Distill stem, random weights, ``--encoder``)
on that frame through ``predict_points``, for the ratio tracker / network on the same machine.

``camera``: on synthetic flights, how far each standing person lands from where the next
frame shows them under each camera-motion estimate (phase correlation, ECC, optical flow).

``detection``: on one or more sets of flights, a checkpoint's detections at its operating
threshold against the flights' ground truth: recall and precision at ``--radius`` px per flight
and pooled (95 % interval by resampling flights), points against people per frame, and how the
confidences separate true from false points (AUROC, ECE;
:mod:`dotloc.evaluation.calibration`). Prints a Markdown table and writes ``--json``.

``threshold``: on validation flights (seed 1, never scored), recall and precision at each
candidate threshold, and the operating threshold that holds on every set
(:mod:`dotloc.evaluation.operating_point`); ``detection`` and ``ablation`` take it as
``--threshold``, and ``src/export.py format=weights threshold=`` stores it with the weights.

``ablation``: on synthetic flights (``python -m dotloc.data.synthetic.flights``), detections
simulated from the ground truth (:mod:`dotloc.tracking.simulate`) or, with ``--ckpt``, from a
trained checkpoint, the tracker variants of
``VARIANTS`` one after another, each scored by :func:`dotloc.tracking.evaluate.evaluate_tracks`
(the metrics of src/eval_tracks.py). Prints a Markdown table and writes ``--json``.

    python benchmarks/bench_tracking.py speed --people 1000 --frames 30 --network --encoder mit_b0
    python -m dotloc.data.synthetic.flights --root data/flights --n 6 --frames 60 --seed 1
    python benchmarks/bench_tracking.py camera --flights data/flights
    python benchmarks/bench_tracking.py ablation --flights data/flights
    python benchmarks/bench_tracking.py ablation --flights data/flights --ckpt best.ckpt
    python benchmarks/bench_tracking.py detection --flights data/flights data/flights_b \\
        --ckpt best.ckpt --radius 10 --json detection.json
    python benchmarks/bench_tracking.py threshold --flights data/flights_a data/flights_a_hd \\
        --ckpt best.ckpt --json threshold.json
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from dotloc.machine import cpu_name
from dotloc.tracking.camera_motion import CameraMotionEstimator
from dotloc.tracking.eval_task import SUMMARY_KEYS
from dotloc.tracking.tracker import Tracker

BASE = {
    "name": "dotloc",
    "max_distance": 20.0,
    "max_missed": 3,
    "min_hits": 2,
    "motion": "constant_velocity",
    "compensate": "phase_correlation",
    "assignment": "max_pairs",
}
FIXED = {**BASE, "assignment": "min_cost"}
APPEARANCE = {**FIXED, "appearance": {"weight": 0.02}}
EDGE = {**APPEARANCE, "edge_confidence": 0.8}
# Metres are on the camera's ground (the flights' pxPerMetre, dotloc.video.camera): the values
# chosen in the synthetic world's metres times 4/5 (dotloc.data.synthetic.camera.WORLD_SCALE).
MERGE = {"max_gap": 6, "radius_m": 0.4, "speed_mps": 0.56, "min_length": 1, "min_confidence": 0.0}
ECC = {**EDGE, "compensate": "ecc"}
COHERENT = {**ECC, "fresh_motion": "coherent", "guess_confidence": 0.3}
TIGHT = {**COHERENT, "max_distance": 15.0, "velocity_smoothing": 0.3}
LONG = {
    **MERGE,
    "long_gap": 40,
    "long_radius_m": 0.8,
    "long_drift_mps": 0.04,
    "long_stand_mps": 0.2,
}
WEAK = {**LONG, "min_length": 3, "min_confidence": 0.4}
# Each row adds one part to the one before (the anchors' table); the first two are the max-pairs
# tracker (assignment=max_pairs), without and with camera-motion compensation. The sixth row was
# tracker=dotloc_plus until generator 4; the tenth is tracker=dotloc_plus now. The last four
# are alternatives laid on the tenth.
VARIANTS: list[tuple[str, dict, dict | None]] = [
    ("max-pairs tracker, no camera-motion compensation", {**BASE, "compensate": None}, None),
    ("max-pairs tracker (+ CMC)", dict(BASE), None),
    ("+ min-cost assignment (tracker=dotloc)", dict(FIXED), None),
    ("+ colour re-identification", dict(APPEARANCE), None),
    ("+ births at the frame edge from confidence (>= 0.8)", dict(EDGE), None),
    ("+ unique-people merging (stitching; dotloc_plus before)", dict(EDGE), dict(MERGE)),
    ("+ rotation-aware camera motion (ECC)", dict(ECC), dict(MERGE)),
    ("+ coherent first steps", dict(COHERENT), dict(MERGE)),
    ("+ 15 px gate, velocity smoothing 0.3", dict(TIGHT), dict(MERGE)),
    ("+ long-gap re-identification (tracker=dotloc_plus)", dict(TIGHT), dict(LONG)),
    (
        "  dotloc_plus + cascade: tracks seen once search 1.6 m",
        {**TIGHT, "cascade": True, "new_gate_m": 1.6},
        dict(LONG),
    ),
    ("  dotloc_plus + deaths from confidence (weak tracks dropped)", dict(TIGHT), dict(WEAK)),
    ("  dotloc_plus + first steps up to 1.6 m (step_m: 1.6)", {**TIGHT, "step_m": 1.6}, dict(LONG)),
    ("  dotloc_plus + altitude-aware gate (gate_m: 0.4)", {**TIGHT, "gate_m": 0.4}, dict(LONG)),
]




def crowd_frames(n_people: int, n_frames: int, size: tuple[int, int], seed: int = 0) -> list:
    """Detections (N, 3) per frame of ``n_people`` walkers under a drifting camera."""
    rng = np.random.default_rng(seed)
    w, h = size
    pos = rng.random((n_people, 2)) * [w, h]
    vel = rng.normal(0, 3.0, (n_people, 2))
    drift = np.array([4.0, -2.0])
    out = []
    for _ in range(n_frames):
        pos = pos + vel + drift
        pos[:, 0] %= w
        pos[:, 1] %= h
        keep = rng.random(n_people) > 0.05
        pts = pos[keep] + rng.normal(0, 1.0, (int(keep.sum()), 2))
        fp = rng.random((10, 2)) * [w, h]
        xy = np.concatenate([pts, fp])
        out.append(np.column_stack([xy, rng.random(len(xy))]))
    return out


def run_speed(args: argparse.Namespace) -> dict:
    """Milliseconds per frame: tracker update, camera-motion estimate, optionally the network."""
    size = (args.width, args.height)
    frames = crowd_frames(args.people, args.frames + args.warmup, size)
    appearance = {"weight": 0.02} if args.appearance else None
    fresh = "coherent" if args.coherent else "zero"
    tracker = Tracker(max_distance=20.0, compensate=None, appearance=appearance, fresh_motion=fresh)
    colour = None
    if args.appearance:  # a colour frame for the descriptors (camera motion is timed below)
        colour = (np.random.default_rng(2).random((args.height, args.width, 3)) * 255).astype(
            np.uint8
        )
    times = []
    for k, det in enumerate(frames):
        start = time.perf_counter()
        tracker.update(det, colour)
        if k >= args.warmup:
            times.append(1000 * (time.perf_counter() - start))
    rng = np.random.default_rng(1)
    import cv2

    image = (rng.random((args.height, args.width)) * 255).astype(np.uint8)
    image = np.ascontiguousarray(cv2.GaussianBlur(image, (0, 0), 2.0))  # texture, not noise
    estimator = CameraMotionEstimator(args.compensate)
    estimator(image)
    cmc = []
    for k in range(max(3, args.frames // 5)):
        moved = np.roll(image, (k + 1) * 3, axis=1)
        start = time.perf_counter()
        estimator(moved)
        cmc.append(1000 * (time.perf_counter() - start))
    result = {
        "people_per_frame": args.people,
        "tracker": "dotloc"
        + (" + colour re-identification" if args.appearance else "")
        + (" + coherent first steps" if args.coherent else ""),
        "camera_motion": args.compensate,
        "frame_size": list(size),
        "tracker_ms_per_frame": statistics.median(times),
        "camera_motion_ms_per_frame": statistics.median(cmc),
        "live_tracks_at_end": len(tracker.tracks),
        "cpu": cpu_name(),
    }
    if args.network:
        import torch

        import dotloc
        from dotloc.inference import predict_points

        device = torch.device(args.device)
        model = dotloc.build_model(args.encoder, stem="pd", factor=4).eval().to(device)
        rgb = (rng.random((args.height, args.width, 3)) * 255).astype(np.uint8)
        net = []
        for k in range(args.network_runs + 1):
            if device.type == "cuda":
                torch.cuda.synchronize()
            start = time.perf_counter()
            predict_points(model, [rgb], threshold=0.5, half=args.half)
            if device.type == "cuda":
                torch.cuda.synchronize()
            if k:
                net.append(1000 * (time.perf_counter() - start))
        result.update(
            {
                "network": f"{args.encoder} + PD (random weights), {args.device}",
                "network_ms_per_frame": statistics.median(net),
            }
        )
        total = result["tracker_ms_per_frame"] + result["camera_motion_ms_per_frame"]
        result["tracking_to_network_ratio"] = total / result["network_ms_per_frame"]
    return result


def checkpoint_detector(
    ckpt: str, threshold: float | None = None, isolated_threshold: float | str | None = None
) -> tuple[Callable, dict]:
    """The detector of checkpoint ``ckpt`` with its own extraction settings (its operating
    threshold and neighbour support, unless ``threshold`` / ``isolated_threshold`` are given;
    ``"none"`` turns support off) and what it is (``info``: kind, path, device, threshold, ...)."""
    from dotloc.inference.predict_task import detector_from_config

    return detector_from_config({
        "ckpt": ckpt, "device": "auto", "threshold": threshold,
        "isolated_threshold": isolated_threshold,
    })


def network_detections(
    ckpt: str, sequences: list, detector: Callable | None = None
) -> dict[str, list[np.ndarray]]:
    """Each sequence's detections (N, 3) per frame from checkpoint ``ckpt`` (its own
    extraction settings), computed once and shared by every variant. ``detector`` (a list of
    RGB frames to a list of (N, 3) arrays) replaces the checkpoint's."""
    if detector is None:
        detector, _info = checkpoint_detector(ckpt)
    out = {}
    for seq in sequences:
        out[seq.name] = [
            detector([np.ascontiguousarray(frame[:, :, ::-1])])[0] for frame in seq.frames()
        ]
        print(
            f"detected {seq.name}: {np.mean([len(d) for d in out[seq.name]]):.1f} points per frame",
            flush=True,
        )
    return out


def stitch_changes(pairs: list[str]) -> dict[str, float]:
    """``--stitch radius_m=0.3 max_gap=3`` as options of StitchOptions."""
    from dotloc.tracking.stitching import StitchOptions

    known = set(StitchOptions.__dataclass_fields__)
    out: dict[str, float] = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep or key not in known:
            raise SystemExit(f"--stitch {pair!r}: give KEY=VALUE with KEY one of {sorted(known)}.")
        try:
            out[key] = (
                int(value) if key in ("max_gap", "min_length", "velocity_frames") else float(value)
            )
        except ValueError:
            raise SystemExit(f"--stitch {pair!r}: {value!r} is not a number.") from None
    return out


def run_ablation(args: argparse.Namespace) -> list[dict]:
    """Every variant of ``VARIANTS`` on the flights with simulated detections."""
    from dotloc.tracking.evaluate import evaluate_tracks
    from dotloc.tracking.mot import TrackSet
    from dotloc.tracking.run import open_sequences, track_sequence
    from dotloc.tracking.simulate import DetectionNoise, simulate_frame
    from dotloc.tracking.stitching import StitchOptions, flight_transforms, stitch_tracks
    from dotloc.tracking.trackers import build_tracker

    noise = DetectionNoise(
        miss=args.miss, false_positives=args.false_positives, jitter=args.jitter, seed=args.seed
    )
    sequences = open_sequences(args.flights)
    cached = None
    if args.ckpt:
        detector, _info = checkpoint_detector(args.ckpt, getattr(args, "threshold", None))
        cached = network_detections(args.ckpt, sequences, detector)
    rows = []
    known = [v[0] for v in VARIANTS] + ["norfair (Kalman, + CMC)"]
    if args.reference not in known:
        raise SystemExit(f"--reference {args.reference!r} is not a row; choose one of {known}.")
    variants = VARIANTS if not args.only else [v for v in VARIANTS if v[0] in args.only]
    if args.norfair:
        variants = [
            *variants,
            ("norfair (Kalman, + CMC)", {"name": "norfair", "distance_threshold": 20.0}, None),
        ]
    changes = stitch_changes(args.stitch)
    tracker_opts = tracker_changes(args.tracker)
    for label, options, stitch in variants:
        if options.get("name") == "dotloc":
            options = {**options, **tracker_opts}
        if stitch is not None:
            stitch = {**stitch, **changes}
        gts, preds, track_ms = [], [], []
        for seq in sequences:
            tracker = build_tracker(options)
            if seq.px_per_m and hasattr(tracker, "px_per_m"):
                tracker.px_per_m = seq.px_per_m
            frames = seq.gt.by_frame()

            def detect(_f, t, frames=frames, size=seq.size, name=seq.name):
                if cached is not None:
                    return cached[name][t - 1]
                return simulate_frame(frames[t - 1], size, noise, t)

            run = track_sequence(seq.frames(), detect, tracker)
            track_ms.append(1000 * run.track_s / max(run.n_frames, 1))
            out = run.rows
            if stitch is not None:
                out = stitch_tracks(
                    out, flight_transforms(run.motions), seq.px_per_m, StitchOptions(**stitch)
                )
            gts.append(seq.gt)
            preds.append(TrackSet(seq.name, seq.gt.length, out))
        report = evaluate_tracks(gts, preds)
        m = report.metrics
        row = {
            "variant": label,
            "tracker": options,
            "stitch": stitch,
            "track_ms": float(np.mean(track_ms)),
            "per_flight": [
                {k: r[k] for k in ("sequence", "gt_ids", "pred_ids", "idsw", "hota")}
                for r in report.per_sequence
            ],
        }
        row.update({k: m[k] for k in SUMMARY_KEYS if k in m})
        rows.append(row)
        print(
            f"| {label} | {m['hota']:.3f} | {m['assa']:.3f} | {m['idsw']} | "
            f"{m['idsw_per_100_gt_ids']:.1f} | {m['tr_nmae']:.3f} | {m['tr_mae']:.1f} | "
            f"{m['video_miae']:.2f} | {m['video_moae']:.2f} | {m['t_map']:.1f} | "
            f"{m['false_ids']} / {m['split_ids']} / {m['lost_gt_ids']} | {row['track_ms']:.1f} |",
            flush=True,
        )
    add_factors(rows, args.reference)
    return rows


def add_factors(rows: list[dict], reference: str) -> None:
    """Each row's Tr-nMAE and ID-switch factor against the ``reference`` row (how many times
    lower), with paired bootstrap intervals over flights; printed as a second table."""
    from dotloc.tracking.flight_intervals import factor_interval, rate_factor_interval

    ref = next((r for r in rows if r["variant"] == reference), None)
    if ref is None:
        print(f"\nNo factors: the reference row {reference!r} was not run (add it to --only).")
        return

    def errors(row):
        flights = row["per_flight"]
        rel = [abs(f["pred_ids"] - f["gt_ids"]) / max(f["gt_ids"], 1) for f in flights]
        return np.array(rel), np.array([f["idsw"] for f in flights], float)

    ref_rel, ref_sw = errors(ref)
    print(f"\nFactors against {reference!r} (how many times lower; 95 % paired bootstrap over flights):\n")
    print("| variant | Tr-nMAE factor | ID-SW factor |")
    print("|---|---:|---:|")
    for row in rows:
        rel, sw = errors(row)
        tr = factor_interval(ref_rel, rel)
        idsw = rate_factor_interval(ref_sw, sw)
        row["vs_reference"] = {"reference": reference, "tr_nmae": tr.as_dict(), "idsw": idsw.as_dict()}
        print(
            f"| {row['variant']} | {tr.estimate:.2f} [{tr.low:.2f}, {tr.high:.2f}] | "
            f"{idsw.estimate:.2f} [{idsw.low:.2f}, {idsw.high:.2f}] |",
            flush=True,
        )


def camera_residuals(sequence, methods: tuple[str, ...]) -> dict[str, np.ndarray]:
    """Per method, how far each standing person's point lands from where the next frame shows
    it (pixels) under the estimated camera motion; "standing": the inliers of a similarity
    fitted to the ground truth's points of the people in both frames (RANSAC, 2 px). Under
    ``"rotation"``: that similarity's rotation per frame pair (degrees)."""
    import cv2

    from dotloc.tracking.camera_motion import apply_affine

    frames = sequence.gt.by_frame()
    motions = {}
    for method in methods:
        estimator = CameraMotionEstimator(method)
        motions[method] = [estimator(image).matrix for image in sequence.frames()]
    out: dict[str, list[float]] = {m: [] for m in (*methods, "rotation")}
    for t in range(1, len(frames)):
        before = {int(r[1]): r[2:4] for r in frames[t - 1]}
        after = {int(r[1]): r[2:4] for r in frames[t]}
        both = [i for i in before if i in after]
        if len(both) < 3:
            continue
        p = np.array([before[i] for i in both])
        q = np.array([after[i] for i in both])
        fit, inliers = cv2.estimateAffinePartial2D(p, q, method=cv2.RANSAC, ransacReprojThreshold=2.0)
        if inliers is None:
            continue
        keep = inliers.ravel() == 1
        out["rotation"].append(float(np.degrees(np.arctan2(fit[1, 0], fit[0, 0]))))
        for method in methods:
            moved = apply_affine(motions[method][t], p[keep])
            out[method].extend(np.hypot(*(moved - q[keep]).T).tolist())
    return {m: np.asarray(v) for m, v in out.items()}


def run_camera(args: argparse.Namespace) -> list[dict]:
    """Camera-motion residuals of each method on each flight (median, 90th, 99th percentile)."""
    from dotloc.tracking.run import open_sequences

    methods = ("phase_correlation", "ecc", "optical_flow")
    rows = []
    for seq in open_sequences(args.flights):
        res = camera_residuals(seq, methods)
        if res["rotation"].size == 0:
            print(f"| {seq.name} | fewer than 3 people in two frames: no residuals |", flush=True)
            continue
        row = {"flight": seq.name, "rotation_deg_median": float(np.median(np.abs(res["rotation"])))}
        for m in methods:
            v = res[m]
            row[m] = {
                "median_px": float(np.median(v)),
                "p90_px": float(np.percentile(v, 90)),
                "p99_px": float(np.percentile(v, 99)),
            }
        rows.append(row)
        cells = " | ".join(
            f"{row[m]['median_px']:.1f} / {row[m]['p90_px']:.1f} / {row[m]['p99_px']:.1f}"
            for m in methods
        )
        print(f"| {seq.name} | {row['rotation_deg_median']:.2f} | {cells} |", flush=True)
    return rows


def flight_frames(seq, detections: list[np.ndarray]) -> list:
    """The evaluation frames of one flight: its ground-truth points (x, y of the ``gt.txt``
    rows) and ``detections`` of each frame."""
    from dotloc.evaluation.frames import Frame

    frames = seq.gt.by_frame()
    if len(detections) != len(frames):
        raise SystemExit(
            f"{seq.name}: {len(detections)} frames read but seqLength is {len(frames)}; "
            "check the flight's img1/ against its seqinfo.ini."
        )
    return [
        Frame(seq.name, t, frames[t - 1][:, 2:4], detections[t - 1])
        for t in range(1, len(frames) + 1)
    ]


def detected_flight_set(root, ckpt: str, detector: Callable) -> tuple[list, list]:
    """The flights of ``root`` that have ground truth, and their evaluation frames with
    ``detector``'s points."""
    from dotloc.tracking.run import open_sequences

    sequences = [s for s in open_sequences(root) if s.gt is not None]
    if not sequences:
        raise SystemExit(f"--flights {root}: no sequence with gt/gt.txt there.")
    detections = network_detections(ckpt, sequences, detector)
    frames = [f for seq in sequences for f in flight_frames(seq, detections[seq.name])]
    return sequences, frames


DETECTION_HEADER = (
    "| flight set / flight | frames | people / frame | points / frame | recall [95 %] "
    "| precision [95 %] | F1 | AUROC (TP vs FP) | ECE |\n"
    "|---|---:|---:|---:|---:|---:|---:|---:|---:|"
)


def _cell(value: float | None, digits: int = 3) -> str:
    return "n/a" if value is None else f"{value:.{digits}f}"


def detection_row(label: str, s, intervals: bool) -> str:
    """One Markdown row of a :class:`~dotloc.evaluation.calibration.DetectionCalibration`."""

    def rate(value: float, ci) -> str:
        return f"{value:.3f} [{ci.low:.3f}, {ci.high:.3f}]" if intervals else f"{value:.3f}"

    return (
        f"| {label} | {s.n_frames} | {s.people_per_frame:.1f} | {s.points_per_frame:.1f} | "
        f"{rate(s.recall, s.recall_ci)} | {rate(s.precision, s.precision_ci)} | {s.f1:.3f} | "
        f"{_cell(s.auroc)} | {_cell(s.ece)} |"
    )


def run_detection(args: argparse.Namespace, detector: Callable | None = None) -> dict:
    """Detection recall and precision at ``--radius`` px at the checkpoint's operating
    threshold, per flight and pooled over each ``--flights`` root (intervals by resampling
    flights), and how its confidences separate true from false points (AUROC, ECE, the
    reliability table). ``detector`` replaces the checkpoint's (tests)."""
    from dotloc.evaluation.bootstrap import Resampling
    from dotloc.evaluation.calibration import score_detections

    info: dict = {"kind": "custom"}
    if detector is None:
        detector, info = checkpoint_detector(args.ckpt, getattr(args, "threshold", None))
    resampling = Resampling(n_boot=args.n_boot, seed=args.seed)
    sets, rows = [], []
    for root in args.flights:
        sequences, frames = detected_flight_set(root, args.ckpt, detector)
        scores = score_detections(frames, args.radius, args.bins, resampling)
        pooled = scores.as_dict()
        per_flight = pooled.pop("per_sequence")
        sets.append(
            {
                "flights": str(root),
                "n_flights": len(sequences),
                **pooled,
                "per_flight": [{"flight": k, **v} for k, v in per_flight.items()],
            }
        )
        flights = f"{len(sequences)} flight" + ("s" if len(sequences) != 1 else "")
        rows.append(detection_row(f"**{root}** ({flights})", scores, True))
        rows.extend(
            detection_row(f"{root} / {name}", s, False) for name, s in scores.per_sequence.items()
        )
    print(f"\nDetections at {args.radius:g} px, operating threshold {info.get('threshold')}:\n")
    print(DETECTION_HEADER)
    print("\n".join(rows), flush=True)
    return {
        "radius": args.radius,
        "ckpt": args.ckpt,
        "operating_threshold": info.get("threshold"),
        "detector": info,
        "n_boot": args.n_boot,
        "cpu": cpu_name(),
        "flight_sets": sets,
    }


def run_threshold(args: argparse.Namespace, detector: Callable | None = None) -> dict:
    """Detection recall and precision at ``--radius`` px at each of ``--thresholds`` on every
    ``--flights`` set (validation flights), and the threshold ``--rule`` chooses for all of them
    (:mod:`dotloc.evaluation.operating_point`); with ``--isolated-thresholds``, also each pair
    of isolated threshold and ``--support-radii`` radius (neighbour support), the operating
    point being the best of all. ``detector`` replaces the checkpoint's (tests); it must extract
    at the lowest threshold or below, without support."""
    from dotloc.evaluation.operating_point import (
        check_thresholds,
        choose_operating_point,
        choose_threshold,
        operating_value,
        support_sweep,
        threshold_sweep,
    )

    levels = check_thresholds(args.thresholds)
    info: dict = {"kind": "custom"}
    if detector is None:
        # every point at the lowest threshold: a support the checkpoint stores is swept, not applied
        detector, info = checkpoint_detector(args.ckpt, levels[0], isolated_threshold="none")
    frame_sets = {str(root): detected_flight_set(root, args.ckpt, detector)[1] for root in args.flights}
    candidates: dict = {None: {n: threshold_sweep(f, levels, args.radius) for n, f in frame_sets.items()}}
    for iso in args.isolated_thresholds or []:
        for r in args.support_radii:
            candidates[(iso, r)] = {
                n: support_sweep(f, levels, iso, r, args.radius) for n, f in frame_sets.items()
            }
    key, chosen = choose_operating_point(candidates, args.rule)
    names = list(frame_sets)
    print(f"\nDetections at {args.radius:g} px; recall / precision / points per frame per set:\n")
    print("| threshold | isolated threshold, radius | " + " | ".join(names) + " |")
    print("|---:|---|" + "---:|" * len(names))
    rows = []
    for cand, sweeps in candidates.items():
        support = "none" if cand is None else f"{cand[0]:g}, {cand[1]:g} px"
        for i, row in enumerate(next(iter(sweeps.values()))):
            t = row.threshold
            cells = [
                f"{sweeps[n][i].recall:.3f} / {sweeps[n][i].precision:.3f} / {sweeps[n][i].points_per_frame:.1f}"
                for n in names
            ]
            mark = " **chosen**" if (cand, t) == (key, chosen) else ""
            print(f"| {t:g}{mark} | {support} | " + " | ".join(cells) + " |", flush=True)
        own = choose_threshold(sweeps, args.rule)
        rows.append({
            "isolated_threshold": None if cand is None else cand[0],
            "support_radius": None if cand is None else cand[1],
            "chosen_threshold": own,
            "value": operating_value(sweeps, own, args.rule)[0],
            "flight_sets": {n: [r.as_dict() for r in sweep] for n, sweep in sweeps.items()},
        })
    iso, radius = (None, None) if key is None else key
    print(f"\nchosen ({args.rule}): threshold {chosen:g}" + (
        "" if key is None else f", isolated threshold {iso:g}, support radius {radius:g} px"
    ))
    return {
        "radius": args.radius,
        "ckpt": args.ckpt,
        "rule": args.rule,
        "chosen_threshold": chosen,
        "chosen_isolated_threshold": iso,
        "chosen_support_radius": radius,
        "detector": info,
        "cpu": cpu_name(),
        "flight_sets": rows[0]["flight_sets"],
        "support": rows[1:],
    }


def tracker_changes(pairs: list[str]) -> dict[str, float]:
    """``--tracker max_distance=12 edge_confidence=0.6``: numeric options of every row's tracker."""
    import inspect

    numeric = {
        name
        for name, p in inspect.signature(Tracker.__init__).parameters.items()
        if name != "appearance"
        and (
            p.default is None
            or isinstance(p.default, (int, float))
            and not isinstance(p.default, bool)
        )
    }
    out: dict[str, float] = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep or key not in numeric:
            raise SystemExit(
                f"--tracker {pair!r}: give KEY=VALUE with KEY one of {sorted(numeric)}."
            )
        try:
            out[key] = int(value) if key in ("max_missed", "min_hits") else float(value)
        except ValueError:
            raise SystemExit(f"--tracker {pair!r}: {value!r} is not a number.") from None
    return out


def score(text: str) -> float:
    """A peak threshold in (0, 1), as the detector takes it, from the command line (argparse
    names a bad one)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not 0.0 < value < 1.0:
        raise argparse.ArgumentTypeError(f"threshold {text} is outside (0, 1); e.g. 0.3")
    return value


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    """Command-line options."""
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="command", required=True)
    s = sub.add_parser("speed", help="ms per frame at --people people")
    s.add_argument("--people", type=int, default=1000)
    s.add_argument("--frames", type=int, default=30)
    s.add_argument("--warmup", type=int, default=5)
    s.add_argument("--width", type=int, default=3840)
    s.add_argument("--height", type=int, default=2160)
    s.add_argument("--network", action="store_true", help="also time the Dot network")
    s.add_argument(
        "--appearance", action="store_true", help="the tracker with colour re-identification"
    )
    s.add_argument(
        "--coherent", action="store_true", help="the tracker with coherent first steps"
    )
    s.add_argument(
        "--compensate",
        default="phase_correlation",
        choices=["phase_correlation", "ecc", "optical_flow"],
        help="the camera-motion estimate to time",
    )
    s.add_argument("--encoder", default="mit_b0")
    s.add_argument("--device", default="cpu")
    s.add_argument("--half", action="store_true")
    s.add_argument("--network-runs", type=int, default=3)
    a = sub.add_parser("ablation", help="tracker variants on synthetic flights")
    a.add_argument("--flights", required=True, help="folder of MOTChallenge flight sequences")
    a.add_argument("--miss", type=float, default=0.1)
    a.add_argument("--false-positives", type=float, default=2.0)
    a.add_argument("--jitter", type=float, default=1.5)
    a.add_argument("--seed", type=int, default=0)
    a.add_argument("--norfair", action="store_true", help="add a norfair row")
    a.add_argument(
        "--ckpt", default=None, help="detect with this checkpoint instead of simulating detections"
    )
    a.add_argument("--only", nargs="*", default=None, help="variant labels to run")
    a.add_argument(
        "--reference",
        default="max-pairs tracker (+ CMC)",
        help="the row the other rows' factors (Tr-nMAE, ID switches) are taken against",
    )
    a.add_argument(
        "--stitch",
        nargs="*",
        default=[],
        metavar="KEY=VALUE",
        help="change the stitching of the stitched rows, e.g. radius_m=0.3 max_gap=3",
    )
    a.add_argument(
        "--tracker",
        nargs="*",
        default=[],
        metavar="KEY=VALUE",
        help="change a numeric option of every row's tracker, e.g. max_distance=12",
    )
    c = sub.add_parser("camera", help="camera-motion residuals on synthetic flights")
    c.add_argument("--flights", required=True, help="folder of MOTChallenge flight sequences")
    d = sub.add_parser(
        "detection", help="detection recall / precision at a radius and confidence calibration"
    )
    d.add_argument(
        "--flights", required=True, nargs="+", help="one or more folders of flight sequences"
    )
    d.add_argument("--ckpt", required=True, help="the checkpoint to detect with")
    d.add_argument("--radius", type=float, default=10.0, help="matching radius in pixels")
    d.add_argument("--bins", type=int, default=10, help="confidence bins of the ECE")
    d.add_argument("--n-boot", type=int, default=1000, help="bootstrap replicates")
    d.add_argument("--seed", type=int, default=0, help="bootstrap seed")
    o = sub.add_parser(
        "threshold", help="choose the operating threshold on validation flights"
    )
    o.add_argument(
        "--flights", required=True, nargs="+", help="one or more folders of validation flights"
    )
    o.add_argument("--ckpt", required=True, help="the checkpoint to detect with")
    o.add_argument(
        "--thresholds",
        type=score,
        nargs="+",
        default=[round(0.2 + 0.05 * i, 2) for i in range(11)],
        help="candidate thresholds (default 0.2, 0.25, ..., 0.7)",
    )
    o.add_argument(
        "--isolated-thresholds",
        type=score,
        nargs="*",
        default=[],
        help="also try neighbour support at these isolated thresholds (e.g. 0.4 0.45 0.5)",
    )
    o.add_argument(
        "--support-radii",
        type=float,
        nargs="+",
        default=[20.0],
        help="support radii in pixels tried with each isolated threshold (default 20)",
    )
    o.add_argument("--rule", default="balanced", choices=["balanced", "f1"])
    o.add_argument("--radius", type=float, default=10.0, help="matching radius in pixels")
    for q in (a, d):
        q.add_argument(
            "--threshold",
            type=score,
            default=None,
            help="operating threshold instead of the checkpoint's own",
        )
    for q in (s, a, c, d, o):
        q.add_argument("--json", type=Path, default=None, help="also write the results here")
    return p.parse_args(argv)


def main(argv: list[str] | None = None) -> None:
    """Run the chosen benchmark."""
    args = parse_args(argv)
    if args.command == "speed":
        result = run_speed(args)
        print(json.dumps(result, indent=2))
    elif args.command == "detection":
        result = run_detection(args)
    elif args.command == "threshold":
        result = run_threshold(args)
    elif args.command == "camera":
        print(
            "| flight | rotation per frame (deg, median) "
            "| phase correlation: median / p90 / p99 px | ecc | optical flow |"
        )
        print("|---|---:|---:|---:|---:|")
        result = run_camera(args)
    else:
        print(
            "| variant | HOTA | AssA | ID-SW | ID-SW / 100 GT ids | Tr-nMAE | Tr-MAE | MIAE | MOAE "
            "| T-mAP | false / split / lost ids | track ms/frame |"
        )
        print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
        result = run_ablation(args)
    if args.json is not None:
        args.json.write_text(json.dumps(result, indent=2, default=str) + "\n")


if __name__ == "__main__":
    from dotloc.errors import DotlocError

    try:
        main()
    except DotlocError as error:  # a bad option or file: its message, not a traceback
        raise SystemExit(f"bench_tracking.py: {error}") from None
