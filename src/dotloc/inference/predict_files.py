"""The library API of prediction over files: a detector over images or a video, outputs written.

:mod:`dotloc.inference.predict_points` works on arrays; this module on files, and
:mod:`dotloc.inference.predict_task` runs it from ``conf/predict.yaml`` (``dotloc-predict``).

* :func:`predict_images`: images (a folder, a glob, a file or a list) are read ahead in
  threads, batched through the detector and written by
  :class:`~dotloc.inference.prediction_writer.PredictionWriter` (``points.csv``,
  ``points.json``, ``counts.csv``, ``loc/<stem>_loc.txt``, ``overlays/<stem>.jpg``).
* :func:`predict_video`: frames are streamed from the file (never all in memory), batched
  through the detector and fed with their detections to
  :class:`~dotloc.tracking.video_counter.VideoCounter`, which counts line crossings (``tracks``:
  unique tracks per direction; ``paper``: the paper's tracking-free rule), maps people to the
  ground when a camera pose is known, and writes ``annotated.mp4``, ``positions.csv`` /
  ``.geojson``, ``crossings.csv`` / ``.geojson`` and ``density.png``. With ``counter="none"``
  the frames are only detected: per-frame point files as for images (named
  ``<video stem>_<frame:06d>``) and an annotated video with the dots and each frame's count.

The detector is any callable of :mod:`dotloc.inference.detectors` (a Dot network, the blob
baseline, or an oracle in tests); it gets RGB frames and returns points in their pixels.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from itertools import islice
from pathlib import Path
from typing import TYPE_CHECKING, Any

import cv2
import numpy as np
from tqdm.auto import tqdm

from dotloc.data.images import max_pixels_limit, read_image
from dotloc.data.sources import InputSource, common_root, output_stems, resolve_input
from dotloc.errors import ConfigError, DataError
from dotloc.inference.detectors import Detector
from dotloc.inference.prediction_writer import PredictionWriter
from dotloc.inference.prefetch import background, threaded_map

if TYPE_CHECKING:
    from dotloc.tracking.video_counter import VideoResult

log = logging.getLogger("dotloc.predict")

COUNTERS = ("tracks", "paper", "none")
DEFAULT_FPS = 30.0


@dataclass
class ImagesResult:
    """What :func:`predict_images` did: per image name its count, the files written."""

    counts: dict[str, int]
    n_points: int
    outputs: dict[str, Path]
    skipped: dict[str, str] = field(default_factory=dict)
    seconds: float = 0.0

    @property
    def n_images(self) -> int:
        """Images predicted (the skipped ones not included)."""
        return len(self.counts)


@dataclass
class VideoPrediction:
    """What :func:`predict_video` did.

    ``counts`` are the line crossings per direction (``None`` with ``counter="none"``),
    ``frame_counts`` the number of detections per processed frame (video frame number ->
    count), ``result`` the :class:`~dotloc.tracking.video_counter.VideoResult` of the counter.
    """

    counts: dict[str, int] | None
    n_frames: int
    fps: float
    every: int
    line_y: float | None
    frame_counts: dict[int, int]
    outputs: dict[str, Path]
    notes: list[str] = field(default_factory=list)
    result: VideoResult | None = None
    seconds: float = 0.0


def _progress(total: int | None, unit: str, desc: str, enabled: bool):
    return tqdm(total=total, unit=unit, desc=desc, disable=not enabled, leave=False)


def _check_points(points: list[np.ndarray], n: int) -> list[np.ndarray]:
    if len(points) != n:
        raise ValueError(f"the detector returned points for {len(points)} of {n} images")
    out = []
    for p in points:
        arr = np.asarray(p, dtype=np.float64)
        if arr.size == 0:
            arr = np.zeros((0, 3))
        if arr.ndim != 2 or arr.shape[1] not in (2, 3):
            raise ValueError(f"the detector returned points of shape {arr.shape}; expected (N, 3)")
        if arr.shape[1] == 2:
            arr = np.concatenate([arr, np.ones((len(arr), 1))], axis=1)
        out.append(arr)
    return out


def _as_source(images: InputSource | str | Path | Sequence[str | Path]) -> InputSource:
    if isinstance(images, InputSource):
        if images.kind != "images":
            raise ConfigError(f"{images.source} is a video; use predict_video.")
        return images
    if isinstance(images, (str, Path)):
        source = resolve_input(images)
        if source.kind != "images":
            raise ConfigError(f"{images} is a video; use predict_video.")
        return source
    files = tuple(Path(p) for p in images)
    if not files:
        raise DataError("predict_images got an empty list of images.")
    return InputSource("images", "<list>", files, common_root(list(files)))


def predict_images(
    detector: Detector,
    images: InputSource | str | Path | Sequence[str | Path],
    out_dir: str | Path,
    batch_size: int = 4,
    workers: int = 2,
    csv_points: bool = True,
    json_points: bool = True,
    loc_txt: bool = True,
    overlays: bool = True,
    skip_unreadable: bool = False,
    progress: bool = True,
    max_pixels: int | None = None,
) -> ImagesResult:
    """Detect people in every image and write the per-image files into ``out_dir``.

    Args:
        detector: ``detector(list of RGB uint8 images) -> list of (N, 3)`` in image pixels.
        images: an :class:`~dotloc.data.sources.InputSource`, a path (image, folder,
            glob) or a list of image files.
        batch_size: images per detector call; within a call, images of one size run through
            the model together (a folder of mixed sizes is fine, points are always in each
            image's own pixels).
        workers: threads decoding images ahead of the model (0: decode in this thread).
        csv_points, json_points, loc_txt, overlays: which files to write (``counts.csv``
            always is).
        skip_unreadable: skip an image that cannot be read, with a warning, and list it in
            the result, instead of stopping with a :class:`~dotloc.errors.DataError`.
        progress: a progress bar on the terminal.
        max_pixels: refuse (or with ``skip_unreadable`` skip) an image declaring more pixels;
            None: :func:`~dotloc.data.images.max_pixels_limit`.

    Raises:
        DataError: an image cannot be read, two images would share their output files (see
            :func:`~dotloc.data.sources.output_stems`), or the disk is full
            (:class:`~dotloc.errors.DiskFullError`, naming the file).
    """
    if not isinstance(batch_size, int) or batch_size < 1:
        raise ConfigError(f"batch_size must be a positive int; got {batch_size!r}.")
    max_pixels = max_pixels_limit(max_pixels)
    source = _as_source(images)
    names, stems = source.names, output_stems(source.files, source.root)
    if stems != [p.stem for p in source.files]:
        log.warning(
            "image stems repeat (in different folders, or with different extensions): "
            "loc/ and overlays/ are named after each image's path%s",
            "" if stems[0] == names[0] else " without its extension",
        )
    start = time.perf_counter()
    counts: dict[str, int] = {}
    skipped: dict[str, str] = {}

    def read(i: int) -> tuple[int, np.ndarray | None, str]:
        try:
            return i, read_image(source.files[i], max_pixels=max_pixels), ""
        except DataError as err:
            if not skip_unreadable:
                raise
            return i, None, str(err)

    writer = PredictionWriter(out_dir, csv_points, json_points, loc_txt, overlays)
    bar = _progress(len(source.files), "img", "predict", progress)
    try:
        batch: list[tuple[int, np.ndarray]] = []

        def flush() -> None:
            # equal sizes next to each other, so that the model batches them
            batch.sort(key=lambda item: (item[1].shape, item[0]))
            try:
                points = _check_points(detector([img for _, img in batch]), len(batch))
            except (ConfigError, DataError) as err:  # say which images it was about
                shown = ", ".join(str(source.files[i]) for i, _ in batch[:3])
                more = f" and {len(batch) - 3} more" if len(batch) > 3 else ""
                raise type(err)(f"{err} (image(s) {shown}{more})") from err
            for (i, img), pts in sorted(zip(batch, points), key=lambda pair: pair[0][0]):
                writer.write(names[i], stems[i], pts, img if overlays else None)
                counts[names[i]] = len(pts)
            bar.update(len(batch))
            batch.clear()

        for i, image, error in threaded_map(read, range(len(source.files)), workers):
            if image is None:
                log.warning("skipped: %s", error)
                skipped[names[i]] = error
                bar.update(1)
                continue
            batch.append((i, image))
            if len(batch) == batch_size:
                flush()
        if batch:
            flush()
    except BaseException:
        writer.abort()  # the error of the image that failed is the one to see
        raise
    finally:
        bar.close()
    outputs = writer.close()
    return ImagesResult(counts, writer.n_points, outputs, skipped, time.perf_counter() - start)


def _frame_count(path: Path) -> int:
    cap = cv2.VideoCapture(str(path))
    try:
        return max(0, int(cap.get(cv2.CAP_PROP_FRAME_COUNT) or 0))
    finally:
        cap.release()


def _detected(
    detector: Detector, frames: Iterable[tuple[int, np.ndarray]], batch_size: int
) -> Iterator[tuple[int, np.ndarray, np.ndarray]]:
    """(video frame index, BGR frame, detections) in order, ``batch_size`` frames per call."""
    batch: list[tuple[int, np.ndarray]] = []

    def run() -> list[tuple[int, np.ndarray, np.ndarray]]:
        rgb = [cv2.cvtColor(frame, cv2.COLOR_BGR2RGB) for _, frame in batch]
        points = _check_points(detector(rgb), len(batch))
        out = [(i, frame, pts) for (i, frame), pts in zip(batch, points)]
        batch.clear()
        return out

    for item in frames:
        batch.append(item)
        if len(batch) == batch_size:
            yield from run()
    if batch:
        yield from run()


def predict_video(
    detector: Detector,
    path: str | Path,
    out_dir: str | Path,
    counter: str = "tracks",
    every: int = 1,
    max_frames: int | None = None,
    batch_size: int = 4,
    write_video: bool = True,
    fps: float | None = None,
    csv_points: bool = True,
    json_points: bool = True,
    loc_txt: bool = False,
    progress: bool = True,
    **counter_options: Any,
) -> VideoPrediction:
    """Detect, count and map people in a video file; write the outputs into ``out_dir``.

    Args:
        detector: as for :func:`predict_images` (it gets RGB frames).
        path: the video file.
        counter: ``"tracks"`` (a :class:`~dotloc.tracking.tracker.Tracker`, ``tracker``, and
            unique tracks crossing the line per direction), ``"paper"`` (the paper's
            tracking-free nearest-neighbour rule within ``paper_radius`` pixels) or ``"none"``
            (detections only).
        every: process every n-th frame; ``max_frames``: stop after this many processed.
        batch_size: frames per detector call.
        write_video: write ``annotated.mp4`` (red dots, the line, tracks, the running count
            and, when mapped, the mini-map).
        fps: the video's frame rate; ``None`` reads it from the file (30 if it does not say).
        csv_points, json_points, loc_txt: the per-frame point files of ``counter="none"``.
        progress: a progress bar over frames on the terminal.
        counter_options: keyword arguments of
            :class:`~dotloc.tracking.video_counter.VideoCounter`, its defaults where left out:
            ``tracker``, ``line_y`` (the line's pixel row; ``None``: the frame centre),
            ``paper_radius``, ``camera`` with ``telemetry`` (interpolated to each frame) or a
            fixed ``pose`` (to map people to the ground), ``target_height_m``,
            ``minimap_size``, ``heatmap_cell_m``, ``heatmap_sigma_m``.
    """
    from dotloc.video.video_io import iter_frames, video_fps  # dotloc.video (scipy): videos only

    if counter not in COUNTERS:
        raise ConfigError(f"video.counter={counter!r} is not known; choose one of {COUNTERS}.")
    if not isinstance(every, int) or every < 1:
        raise ConfigError(f"video.every must be an int >= 1; got {every!r}.")
    if max_frames is not None and (not isinstance(max_frames, int) or max_frames < 1):
        raise ConfigError(f"video.max_frames must be null or an int >= 1; got {max_frames!r}.")
    if not isinstance(batch_size, int) or batch_size < 1:
        raise ConfigError(f"batch_size must be a positive int; got {batch_size!r}.")
    path = Path(path)
    if not path.is_file():
        raise DataError(f"video {path} does not exist.")
    notes: list[str] = []
    stored_fps = video_fps(path)  # raises DataError naming the file if it cannot be opened
    if fps is None:
        fps = stored_fps
        if not fps or not math.isfinite(fps):
            fps = DEFAULT_FPS
            notes.append(f"{path.name} does not store its frame rate: {DEFAULT_FPS:g} fps assumed")
    total = math.ceil(_frame_count(path) / every) or None
    if max_frames is not None:
        total = min(total, max_frames) if total else max_frames
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    frames: Iterable[tuple[int, np.ndarray]] = iter_frames(path, every)
    if max_frames is not None:
        frames = islice(frames, max_frames)
    reader = background(frames, depth=2 * batch_size)
    start = time.perf_counter()
    frame_counts: dict[int, int] = {}
    bar = _progress(total, "frame", path.name, progress)
    try:
        detected = _detected(detector, reader, batch_size)
        if counter == "none":
            outputs = _detect_only(
                detected,
                out,
                path.stem,
                fps / every,
                write_video,
                csv_points,
                json_points,
                loc_txt,
                frame_counts,
                bar,
            )
            result, counts, line = None, None, None
            notes.append("counter=none: people are detected, not counted or mapped")
        else:
            from dotloc.tracking.video_counter import VideoCounter  # as above: videos only

            video_counter = VideoCounter(
                counter=counter,
                fps=fps,
                frame_step=every,
                render=write_video,
                duration_s=(_frame_count(path) / fps) or None,  # checks telemetry time units
                **counter_options,
            )

            def pairs() -> Iterator[tuple[np.ndarray, np.ndarray]]:
                for index, frame, det in detected:
                    frame_counts[index] = len(det)
                    bar.update(1)
                    yield frame, det

            result = video_counter.run(pairs(), out_dir=out, write_video=write_video)
            counts, line = dict(result.counts), video_counter.line_y
            outputs = dict(result.outputs)
            notes.extend(result.notes)
            no_pose = counter_options.get("telemetry") is None and counter_options.get("pose") is None
            if counter_options.get("camera") is None or no_pose:
                notes.append(
                    "no camera pose (video.telemetry or video.pose.altitude_m): people were "
                    "counted but not mapped to the ground"
                )
    finally:
        reader.close()  # stops the reading thread, also when counting failed
        bar.close()
    if not frame_counts:
        raise DataError(
            f"no frame could be read from video {path} (empty file or unsupported codec)."
        )
    return VideoPrediction(
        counts=counts,
        n_frames=len(frame_counts),
        fps=float(fps),
        every=every,
        line_y=line,
        frame_counts=frame_counts,
        outputs=outputs,
        notes=notes,
        result=result,
        seconds=time.perf_counter() - start,
    )


def _detect_only(
    detected: Iterable[tuple[int, np.ndarray, np.ndarray]],
    out: Path,
    stem: str,
    fps: float,
    write_video: bool,
    csv_points: bool,
    json_points: bool,
    loc_txt: bool,
    frame_counts: dict[int, int],
    bar: Any,
) -> dict[str, Path]:
    # dotloc.video (scipy) is only loaded for a video
    from dotloc.video.rendering import annotate_frame
    from dotloc.video.video_io import VideoWriter

    writer = PredictionWriter(out, csv_points, json_points, loc_txt, overlays=False)
    video = VideoWriter(out / "annotated.mp4", fps) if write_video else None
    try:
        for index, frame, det in detected:
            name = f"{stem}_{index:06d}"
            writer.write(name, name, det)
            frame_counts[index] = len(det)
            if video is not None:
                video.write(annotate_frame(frame, det, counts={"people": len(det)}))
            bar.update(1)
    except BaseException:
        writer.abort()
        raise
    finally:
        if video is not None:
            video.close()
    outputs = writer.close()
    if video is not None and video.frames:
        outputs["video"] = video.path
    return outputs
