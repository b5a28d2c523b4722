"""Training data pipeline speed at UP-COUNT size: samples/s per worker, split by stage.

Writes a small UP-COUNT tree of 4K JPEGs (textured, ~4 MB each like real frames) into a temporary
folder, then, in one process with one OpenCV / torch thread and freed memory kept in the heap
(what a DataLoader worker has; ``--no-keep-memory``: glibc's default, as loaders had before):

1. JPEG decode: OpenCV vs simplejpeg on the same files (when simplejpeg is installed);
2. each augmentation transform alone (rotation and resized crop as separate transforms), and
   its expected cost per sample; then rotation + resized crop, separate against fused into one
   warp (data.augment.geometry), on the same draws, in alternating samples;
3. the training pipeline stage by stage, with the default augmentation and mosaic p:
   decode (image + labels, 1 + 3 frames for a mosaic), mosaic, augment, pad + normalise, and
   Gaussian targets (dotloc.targets.gaussian_targets on CPU);
4. the DotDataset end to end, and through a DataLoader with ``--workers`` processes;
5. the verdict, last: samples/s of one loader worker with the default recipe
   (conf/data/upcount.yaml: photometric augmentation on the device, uint8 batches) against all
   augmentation on the CPU (photometric=cpu, partners drawn from the whole set and decoded,
   rotation and resized crop as separate transforms, float32 normalised in the worker); also
   the default recipe with geometry=separate, with its decoded frames cached (data.cache=uint8,
   written in the warm-up), and the other mosaic partner choices. All are
   measured in alternating batches of the same frames (each path in turn first), so that a
   machine shared with other work slows all alike. The device photometric time is measured
   on CPU tensors and printed on its own line; it runs on the GPU in training and is not in
   the worker's figure.

Usage: python benchmarks/bench_data.py [--samples 24] [--frames 8] [--points 300] [--workers 2]
       [--rounds 3] [--batch 8] [--verdict-only]
"""

from __future__ import annotations

import argparse
import copy
import dataclasses
import os
import tempfile
import time
import warnings
from pathlib import Path

import albumentations as A
import cv2
import numpy as np
import torch
from omegaconf import OmegaConf

from dotloc.data import DotDataModule, collate_samples, read_image
from dotloc.data.augment import augment, build_augmentation, seed_augmentation
from dotloc.data.images import jpeg_decoder
from dotloc.data.loader_worker import keep_freed_memory
from dotloc.machine import cpu_name
from dotloc.data.mosaic import mosaic
from dotloc.data.network_input import Normalizer, fit_to_network, to_chw_uint8
from dotloc.targets import gaussian_targets

RECIPE = Path(__file__).resolve().parents[1] / "conf" / "data" / "upcount.yaml"

FRAME = (3840, 2160)
NETWORK = (3840, 2176)
MASK = (960, 544)


def textured_frame(seed: int) -> np.ndarray:
    """A 4K RGB frame with smooth structure and sensor-like noise (compresses like a photo)."""
    rng = np.random.default_rng(seed)
    low = rng.integers(0, 255, (135, 240, 3), dtype=np.uint8)
    image = cv2.resize(low, FRAME, interpolation=cv2.INTER_CUBIC).astype(np.int16)
    image += rng.normal(0, 12, image.shape).astype(np.int16)
    return np.clip(image, 0, 255).astype(np.uint8)


def write_tree(root: Path, frames: int, points: int, copies: int = 1) -> list[Path]:
    """An UP-COUNT tree with one training sequence of ``frames`` 4K frames, each file written
    ``copies`` times under its own name (decoding a copy costs what decoding a new frame does)."""
    (root / "train.txt").write_text("0001\n")
    rng = np.random.default_rng(0)
    paths = []
    encoded = []
    for i in range(frames * copies):
        stem = f"0001__{i:04d}__60.0"
        image_path = root / "images" / "0001" / f"{stem}.jpg"
        image_path.parent.mkdir(parents=True, exist_ok=True)
        if i < frames:
            _, data = cv2.imencode(".jpg", textured_frame(i), [cv2.IMWRITE_JPEG_QUALITY, 92])
            encoded.append(data.tobytes())
        image_path.write_bytes(encoded[i % frames])
        label = root / "labels" / "0001" / f"{stem}.txt"
        label.parent.mkdir(parents=True, exist_ok=True)
        xy = rng.uniform(0, [FRAME[0] - 1, FRAME[1] - 1], (points, 2))
        label.write_text("".join(f"{x:.1f} {y:.1f}\n" for x, y in xy))
        paths.append(image_path)
    return paths


def bench_decoders(paths: list[Path], repeats: int = 3) -> None:
    print(
        f"\nJPEG decode, {FRAME[0]}x{FRAME[1]}, mean of {len(paths) * repeats} decodes "
        f"(files {np.mean([p.stat().st_size for p in paths]) / 1e6:.1f} MB):"
    )
    decoders = ["opencv"] + (["simplejpeg"] if jpeg_decoder() == "simplejpeg" else [])
    for decoder in decoders:
        read_image(paths[0], decoder=decoder)
        start = time.perf_counter()
        for _ in range(repeats):
            for path in paths:
                read_image(path, decoder=decoder)
        ms = (time.perf_counter() - start) / (len(paths) * repeats) * 1000
        print(f"  {decoder:<11} {ms:7.1f} ms  (RGB out)")


def bench_stages(dm: DotDataModule, samples: int, device_normalise: bool) -> float:
    dataset = dm.build_dataset("train")
    mosaic_set = dataset.source
    reader = mosaic_set.source
    compose = dataset.augmentation
    seed_augmentation(compose, np.random.default_rng(0))
    normalizer = Normalizer(dm.mean, dm.std)
    rng = np.random.default_rng(0)
    times = {"decode": 0.0, "mosaic": 0.0, "augment": 0.0, "pad_normalise": 0.0, "targets": 0.0}
    n_mosaic = 0
    for i in range(samples):
        t0 = time.perf_counter()
        use_mosaic = rng.random() < dm.mosaic_config.p
        indices = [i % len(reader)] + (list(rng.choice(len(reader), 3)) if use_mosaic else [])
        raws = [reader[int(j)] for j in indices]
        t1 = time.perf_counter()
        raw = raws[0]
        image, points = raw["image"], raw["points"]
        if use_mosaic:
            n_mosaic += 1
            image, points = mosaic([(r["image"], r["points"]) for r in raws], FRAME, rng)
        t2 = time.perf_counter()
        image, points = augment(compose, image, points)
        t3 = time.perf_counter()
        image, points, _ = fit_to_network(image, points, dm.image_size, dm.pad_mode)
        tensor = to_chw_uint8(image) if device_normalise else normalizer(image)
        t4 = time.perf_counter()
        gaussian_targets([torch.from_numpy(points)], dm.image_size, dm.mask_size)
        t5 = time.perf_counter()
        for key, dt in zip(times, (t1 - t0, t2 - t1, t3 - t2, t4 - t3, t5 - t4)):
            times[key] += dt
        del tensor
    total = sum(times.values())
    label = (
        "uint8, normalised on the device"
        if device_normalise
        else "float32 normalised in the worker"
    )
    print(f"\nTraining pipeline by stage ({samples} samples, {n_mosaic} mosaics, {label}):")
    for key, value in times.items():
        print(f"  {key:<14} {value / samples * 1000:8.1f} ms/sample  {100 * value / total:5.1f} %")
    print(
        f"  {'total':<14} {total / samples * 1000:8.1f} ms/sample  -> {samples / total:.2f} samples/s per worker"
    )
    return samples / total


def bench_transforms(dm: DotDataModule, repeats: int = 2) -> None:
    """Each augmentation transform alone on one 4K frame, and its expected cost per sample
    (rotation and resized crop as the two albumentations transforms)."""
    config = dataclasses.replace(dm.augment_config, geometry="separate")
    compose = build_augmentation(config, dm.image_size)
    image = textured_frame(99)
    points = np.random.default_rng(0).uniform(0, [FRAME[0] - 1, FRAME[1] - 1], (300, 2))
    points = points.astype(np.float32)
    rows = []
    for transform in compose.transforms:
        children = getattr(transform, "transforms", None)
        if children is None:
            rows.append((transform, transform.p))
            continue
        weights = sum(child.p for child in children)
        rows += [(child, transform.p * child.p / weights) for child in children]
    print(f"\nAugmentation transforms alone ({FRAME[0]}x{FRAME[1]}, mean of {repeats}):")
    expected = 0.0
    for transform, probability in rows:
        single = copy.deepcopy(transform)
        single.p = 1.0
        with warnings.catch_warnings():  # pixel-only transforms: "no transform for keypoints"
            warnings.simplefilter("ignore", UserWarning)
            alone = A.Compose([single], keypoint_params=A.KeypointParams(format="xy"))
        seed_augmentation(alone, np.random.default_rng(0))
        alone(image=image, keypoints=points)
        start = time.perf_counter()
        for _ in range(repeats):
            alone(image=image, keypoints=points)
        ms = (time.perf_counter() - start) / repeats * 1000
        expected += ms * probability
        name = type(transform).__name__
        print(
            f"  {name:<18} {ms:7.1f} ms when applied, p {probability:.3f} -> "
            f"{ms * probability:6.1f} ms/sample"
        )
    print(f"  {'expected':<18} {expected:7.1f} ms/sample")


def bench_geometry(dm: DotDataModule, samples: int) -> None:
    """Rotation + resized crop alone, separate vs fused into one warp, on the same draws (each
    sample's seed runs both, alternating), at the recipe's p and with both forced."""
    image = textured_frame(98)
    points = np.random.default_rng(1).uniform(0, [FRAME[0] - 1, FRAME[1] - 1], (300, 2))
    points = points.astype(np.float32)
    only = {"hflip_p": 0.0, "vflip_p": 0.0, "quarter_turn_p": 0.0, "canvas_p": 0.0}
    base = dataclasses.replace(dm.augment_config, **only, photometric="device")
    print(f"\nRotation + resized crop ({FRAME[0]}x{FRAME[1]}, {samples} draws, same seeds):")
    for label, forced in (("recipe p", {}), ("both applied", {"rotate_p": 1.0, "crop_p": 1.0})):
        composes = {
            geometry: build_augmentation(
                dataclasses.replace(base, **forced, geometry=geometry), dm.image_size
            )
            for geometry in ("separate", "fused")
        }
        seconds = dict.fromkeys(composes, 0.0)
        for seed in range(-1, samples):  # seed -1: warm-up
            for geometry, compose in composes.items():
                seed_augmentation(compose, max(seed, 0))
                start = time.perf_counter()
                augment(compose, image, points)
                if seed >= 0:
                    seconds[geometry] += time.perf_counter() - start
        ms = {geometry: value / samples * 1000 for geometry, value in seconds.items()}
        print(
            f"  {label:<13} separate {ms['separate']:6.1f} ms/sample, fused {ms['fused']:6.1f} "
            f"ms/sample: {ms['separate'] / ms['fused']:.2f}x"
        )


def bench_loader(dm: DotDataModule, samples: int, workers: int) -> None:
    dataset = dm.build_dataset("train")
    if workers == 0:
        dataset[0]
        start = time.perf_counter()
        for i in range(samples):
            dataset[i % len(dataset)]
        rate = samples / (time.perf_counter() - start)
        print(f"  DotDataset, main process:         {rate:.2f} samples/s")
        return
    loader = torch.utils.data.DataLoader(
        dataset,
        batch_size=1,
        shuffle=True,
        num_workers=workers,
        collate_fn=collate_samples,
        persistent_workers=True,
        prefetch_factor=2,
    )
    iterator = iter(loader)
    for _ in range(workers):  # let every worker start and deliver once
        next(iterator)
    start = time.perf_counter()
    count = 0
    while count < samples:
        try:
            next(iterator)
        except StopIteration:
            iterator = iter(loader)
            continue
        count += 1
    rate = samples / (time.perf_counter() - start)
    print(
        f"  DataLoader, {workers} workers:             {rate:.2f} samples/s ({rate / workers:.2f} per worker, "
        f"{os.cpu_count()} CPU cores)"
    )


def recipe() -> dict:
    """The default recipe's augmentation and mosaic options (conf/data/upcount.yaml)."""
    conf = OmegaConf.to_container(OmegaConf.load(RECIPE), resolve=False)
    return {"augment": conf["augment"], "mosaic": conf["mosaic"]}


def verdict(root: Path, rounds: int, batch: int) -> str:
    """Per-worker samples/s, default recipe vs all augmentation on the CPU, interleaved; also
    the opt-in mosaic partners from the batch (one decode a sample)."""
    options = recipe()
    common = {"batch_size": batch, "num_workers": 0, "frame_size": FRAME}

    def variant(photometric: str, partners: str, geometry: str) -> dict:
        return {
            "augment": {**options["augment"], "photometric": photometric, "geometry": geometry},
            "mosaic": {**options["mosaic"], "partners": partners},
        }

    default = (
        options["augment"].get("photometric", "device"),
        options["mosaic"].get("partners", "dataset"),
        options["augment"].get("geometry", "fused"),
    )
    paths = {
        "old": ("all augmentation on the CPU", ("cpu", "dataset", "separate")),
        "new": ("default recipe", default),
        "separate": ("default recipe, rotation and crop separate", (*default[:2], "separate")),
        "batch": ("device photometric, partners from the batch", ("device", "batch", default[2])),
        "recent": (
            "device photometric, partners from the worker's recent frames",
            ("device", "recent", default[2]),
        ),
    }
    paths = {  # the default recipe is measured once, under its own name
        name: path for name, path in paths.items() if name == "new" or path[1] != default
    }
    paths["cache"] = ("default recipe, decoded frames cached (data.cache=uint8)", default)
    cached = {"cache": "uint8", "cache_dir": root / "frame_cache"}  # written in the warm-up
    modules = {
        name: DotDataModule(
            "upcount", root, NETWORK, MASK, **common, **variant(*choice),
            **(cached if name == "cache" else {}),
        )
        for name, (_, choice) in paths.items()
    }
    sets = {name: module.build_dataset("train") for name, module in modules.items()}
    photometric = modules["new"].device_photometric()
    n = len(sets["new"])
    rng = np.random.default_rng(0)
    seconds = dict.fromkeys([*paths, "device"], 0.0)
    # warm up every path, write the cache, and fill the recent-frames buffer (the steady state)
    passes = max(1, -(-int(options["mosaic"].get("recent_frames", 32)) // n))
    for dataset in sets.values():
        for start in range(0, passes * n, batch):
            indices = [i % n for i in range(start, min(passes * n, start + batch))]
            collate_samples(dataset.__getitems__(indices))
    names = list(sets)
    for round_ in range(rounds):
        indices = [int(i) for i in rng.permutation(n)[:batch]]
        shift = round_ % len(names)  # each path in turn goes first: no place in the order favoured
        for name in names[shift:] + names[:shift]:
            start = time.perf_counter()
            batches = collate_samples(sets[name].__getitems__(indices))
            seconds[name] += time.perf_counter() - start
            if name == "new":
                out = batches  # uint8: the device photometric's input
            del batches  # freed here, not in the next path's time (a float32 batch is 0.8 GB)
        start = time.perf_counter()
        photometric(out["image"], 0, indices, out["content_size"])
        seconds["device"] += time.perf_counter() - start
    samples = rounds * batch
    rate = {name: samples / value for name, value in seconds.items()}
    print(
        f"\nVerdict: {rounds} alternating rounds of one batch of {batch} 4K samples per path, "
        f"one thread ({os.cpu_count()} CPU cores):"
    )
    for name, (label, (phot, partners, geometry)) in paths.items():
        print(
            f"  {label} (photometric={phot}, mosaic partners={partners}, geometry={geometry}): "
            f"{1000 / rate[name]:7.1f} ms/sample, {rate[name]:.2f} samples/s, "
            f"{rate[name] / rate['old']:.2f}x"
        )
    print(
        f"  device photometric, here on CPU tensors (one thread; on the GPU in training, "
        f"not in the worker figure): {1000 / rate['device']:7.1f} ms/sample"
    )
    return (
        f"4K training samples/s per worker: {rate['new']:.2f} (default recipe) vs "
        f"{rate['old']:.2f} (all augmentation on the CPU): {rate['new'] / rate['old']:.2f}x"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=24, help="samples per measurement")
    parser.add_argument("--frames", type=int, default=8, help="4K frames written")
    parser.add_argument("--points", type=int, default=300, help="head points per frame")
    parser.add_argument("--workers", type=int, default=2, help="DataLoader workers (0: skip)")
    parser.add_argument("--rounds", type=int, default=3, help="verdict: batches per path")
    parser.add_argument("--batch", type=int, default=8, help="verdict: batch size (the recipe's)")
    parser.add_argument("--verdict-only", action="store_true", help="skip sections 1-4")
    parser.add_argument(
        "--no-keep-memory",
        action="store_true",
        help="leave glibc's default of returning freed frames to the system (the loader before)",
    )
    args = parser.parse_args()
    cv2.setNumThreads(1)
    torch.set_num_threads(1)
    kept = False if args.no_keep_memory else keep_freed_memory()  # as in every loader worker
    with tempfile.TemporaryDirectory(prefix="bench_data_") as tmp:
        root = Path(tmp)
        start = time.perf_counter()
        copies = max(1, -(-args.batch // args.frames))  # a batch of distinct files
        paths = write_tree(root, args.frames, args.points, copies)
        print(
            f"wrote {args.frames} frames of {FRAME[0]}x{FRAME[1]} with {args.points} points each "
            f"in {time.perf_counter() - start:.1f} s; JPEG decoder in use: {jpeg_decoder()}; "
            f"freed memory kept in the heap (dotloc.data.loader_worker): {kept}; CPU: {cpu_name()}"
        )
        if args.verdict_only:
            print(verdict(root, args.rounds, args.batch))
            return
        bench_decoders(paths[: args.frames])
        cpu = {"augment": {"photometric": "cpu"}}  # sections 2-4: every transform in the worker
        dm = DotDataModule(
            "upcount", root, NETWORK, MASK, batch_size=8, num_workers=0, frame_size=FRAME, **cpu
        )
        bench_transforms(dm)
        bench_geometry(dm, 4 * args.samples)
        bench_stages(dm, args.samples, device_normalise=False)
        bench_stages(
            DotDataModule(
                "upcount",
                root,
                NETWORK,
                MASK,
                num_workers=0,
                frame_size=FRAME,
                normalize_on_device=True,
                **cpu,
            ),
            args.samples,
            device_normalise=True,
        )
        print("\nEnd to end (default augmentation, mosaic p 0.8, float32 normalised):")
        bench_loader(dm, args.samples, 0)
        if args.workers:
            bench_loader(dm, args.samples, args.workers)
        print(verdict(root, args.rounds, args.batch))


if __name__ == "__main__":
    main()
