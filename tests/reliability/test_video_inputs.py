"""Video inputs that used to give silently wrong counts or positions.

* a threshold line outside the frame counted nobody, without a word;
* telemetry in feet, milliseconds or radians with no unit in the header was read as metres,
  seconds and degrees;
* an SRT whose FrameCnt restarts mid-file placed frames at the wrong altitude.
"""

from __future__ import annotations

import ast
import math
import warnings
from pathlib import Path

import numpy as np
import pytest

from dotloc.errors import ConfigError, DataError
from dotloc.tracking.tracker import Track
from dotloc.tracking.video_counter import VideoCounter
from dotloc.video import CameraPose, LineCounter, PaperLineCounter, PinholeCamera
from dotloc.video.srt import parse_srt
from dotloc.video.telemetry import read_telemetry

VIDEO_PACKAGE = Path(__file__).resolve().parents[2] / "src" / "dotloc" / "video"


# -- item 7: the threshold line ------------------------------------------------------------


def _crossing_people(height: int, n_frames: int = 6) -> list[np.ndarray]:
    """Two people walking from the top to the bottom of a frame ``height`` rows high."""
    ys = np.linspace(2, height - 3, n_frames)
    return [np.array([[10.0, y, 0.9], [40.0, y, 0.8]]) for y in ys]


@pytest.mark.parametrize("counter", ["tracks", "paper"])
@pytest.mark.parametrize("line_y", [48, 200.0, -3, 0])
def test_a_line_outside_the_frame_is_refused_naming_the_frame(counter: str, line_y) -> None:
    vc = VideoCounter(counter=counter, line_y=line_y, render=False)
    with pytest.raises(ConfigError, match=r"line_y=.* outside the frame.*rows are 0 to 47") as err:
        vc.run(((None, d) for d in _crossing_people(48)), None, frame_size=(64, 48))
    assert "null for the frame centre (24)" in str(err.value)


def test_a_line_inside_the_frame_still_counts() -> None:
    vc = VideoCounter(counter="paper", line_y=47, render=False, paper_radius=30)
    people = [np.array([[10.0, y, 0.9]]) for y in (40.0, 46.0, 47.5)]
    result = vc.run(((None, d) for d in people), None, frame_size=(64, 48))
    assert result.counts == {"down": 1, "up": 0}


@pytest.mark.parametrize("line_y", [math.nan, math.inf, "middle", True])
def test_a_line_that_is_no_number_is_refused(line_y) -> None:
    with pytest.raises(ConfigError, match="line_y"):
        VideoCounter(line_y=line_y)
    with pytest.raises(ConfigError, match="line_y"):
        LineCounter(line_y)
    with pytest.raises(ConfigError, match="line_y"):
        PaperLineCounter(line_y)


def test_the_line_counters_check_the_line_against_the_frame_height() -> None:
    track = Track(id=1, x=5.0, y=5.0, confidence=1.0, hits=3)
    with pytest.raises(ConfigError, match="outside the frame"):
        LineCounter(100).update([track], 0, frame_height=50)
    with pytest.raises(ConfigError, match="outside the frame"):
        PaperLineCounter(100).update(np.zeros((0, 3)), 0, frame_height=50)
    with pytest.raises(ConfigError, match="outside the frame"):
        LineCounter(100, frame_height=50)


@pytest.mark.parametrize("fps", [math.nan, math.inf, 0.0, -30.0])
def test_a_frame_rate_that_is_no_positive_number_is_refused(tmp_path, fps) -> None:
    from dotloc.video import VideoWriter

    with pytest.raises(ConfigError, match="fps"):
        VideoCounter(fps=fps)
    with pytest.raises(ConfigError, match="fps"):
        VideoWriter(tmp_path / "a.mp4", fps)


# -- item 9: telemetry plausibility ------------------------------------------------------


def _csv(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "flight.csv"
    path.write_text(text)
    return path


def test_altitude_in_feet_without_a_unit_is_refused_naming_column_and_unit(tmp_path) -> None:
    path = _csv(tmp_path, "time_s,height\n0,197\n1,197\n")  # 60 m written in feet
    with pytest.raises(DataError, match=r"column 'height' has no unit and reaches 197") as err:
        read_telemetry(path)
    message = str(err.value)
    assert "likely feet (197 ft = 60 m)" in message and "'height(ft)'" in message
    # with the unit in the header it is converted, and with (m) it is taken as written
    assert read_telemetry(_csv(tmp_path, "time_s,height(ft)\n0,197\n1,197\n")).rel_alt[0] == (
        pytest.approx(60.05, abs=0.01)
    )
    assert read_telemetry(_csv(tmp_path, "time_s,height(m)\n0,197\n1,197\n")).rel_alt[0] == 197


def test_altitude_beyond_any_drone_ceiling_is_refused_even_in_metres(tmp_path) -> None:
    with pytest.raises(DataError, match=r"column 'rel_alt\(m\)' reaches 1640 m.*500 m"):
        read_telemetry(_csv(tmp_path, "time_s,rel_alt(m)\n0,1640\n1,1640\n"))
    with pytest.raises(DataError, match=r"'rel_alt\(m\)' reaches -900 m"):
        read_telemetry(_csv(tmp_path, "time_s,rel_alt(m)\n0,-900\n1,30\n"))


def test_srt_altitude_beyond_the_ceiling_is_refused() -> None:
    srt = "1\n00:00:00,000 --> 00:00:01,000\n[rel_alt: 2750.0 abs_alt: 3000.0]\n"
    with pytest.raises(DataError, match=r"SRT <srt>: field 'rel_alt' reaches 2750 m"):
        parse_srt(srt)


def test_gimbal_pitch_in_radians_is_refused(tmp_path) -> None:
    path = _csv(tmp_path, "time_s,rel_alt,gimbal_pitch\n0,50,-1.5708\n1,50,-1.2\n")
    with pytest.raises(DataError, match=r"column 'gimbal_pitch' .*likely radians") as err:
        read_telemetry(path)
    assert "'gimbal_pitch(rad)'" in str(err.value)
    tel = read_telemetry(_csv(tmp_path, "time_s,rel_alt,gimbal_pitch(rad)\n0,50,-1.5708\n1,50,-0.7854\n"))
    assert np.allclose(tel.gimbal_pitch, [-90.0, -45.0], atol=1e-3)


@pytest.mark.parametrize("values", [("90", "80"), ("-120", "-90"), ("10", "5")])
def test_gimbal_pitch_outside_minus_90_to_0_is_refused(tmp_path, values) -> None:
    path = _csv(tmp_path, f"time_s,rel_alt,gb_pitch\n0,50,{values[0]}\n1,50,{values[1]}\n")
    with pytest.raises(DataError, match=r"column 'gb_pitch' .*degrees in \[-90, 0\]"):
        read_telemetry(path)


def test_srt_gimbal_pitch_outside_the_range_is_refused() -> None:
    srt = "1\n00:00:00,000 --> 00:00:01,000\n[rel_alt: 50.0] [gb_yaw: 0.0 gb_pitch: 45.0]\n"
    with pytest.raises(DataError, match=r"field 'gb_pitch' .*degrees in \[-90, 0\]"):
        parse_srt(srt)


def test_a_plausible_log_and_a_small_gimbal_overshoot_pass(tmp_path) -> None:
    tel = read_telemetry(
        _csv(tmp_path, "time_s,rel_alt,gimbal_pitch\n0,0,-90.4\n1,60,-0.5\n2,118,-45\n")
    )
    assert tel.gimbal_pitch.min() == pytest.approx(-90.4)


def test_default_and_fixed_pitch_are_checked() -> None:
    with pytest.raises(ConfigError, match=r"pitch_deg.*-1.57.*radians"):
        VideoCounter(camera=PinholeCamera.dji_mini_2(), pose=CameraPose(50.0, pitch_deg=-1.57))
    with pytest.raises(ConfigError, match=r"pitch_deg.*\[-90, 0\]"):
        VideoCounter(camera=PinholeCamera.dji_mini_2(), pose=CameraPose(50.0, pitch_deg=30.0))
    with pytest.raises(ConfigError, match="altitude_m"):
        VideoCounter(camera=PinholeCamera.dji_mini_2(), pose=CameraPose(1640.0))


def test_default_pitch_of_the_reader_is_checked(tmp_path) -> None:
    with pytest.raises(ConfigError, match=r"pitch_deg.*\[-90, 0\]"):
        read_telemetry(_csv(tmp_path, "time_s,rel_alt\n0,50\n1,50\n"), default_pitch=90.0)


def _ms_log(tmp_path: Path, header: str = "time") -> Path:
    rows = "".join(f"{t},50\n" for t in range(0, 2000, 100))  # 1.9 s at 10 Hz, in ms
    return _csv(tmp_path, f"{header},rel_alt\n{rows}")


def test_time_in_milliseconds_without_a_unit_is_refused_against_the_video(tmp_path) -> None:
    tel = read_telemetry(_ms_log(tmp_path))  # alone, 0..1900 s is a plausible flight log
    cam = PinholeCamera.dji_mini_2()
    with pytest.raises(DataError, match=r"column 'time' spans 1900 s.*video lasts 2 s") as err:
        VideoCounter(camera=cam, telemetry=tel, fps=30.0, duration_s=2.0)
    assert "likely in milliseconds" in str(err.value) and "'time(ms)'" in str(err.value)
    # declared units are trusted, and a log of whole seconds covering the video is fine
    ms = read_telemetry(_ms_log(tmp_path, "time(ms)"))
    VideoCounter(camera=cam, telemetry=ms, fps=30.0, duration_s=2.0)
    sec = read_telemetry(_csv(tmp_path, "time,rel_alt\n0,50\n1,50\n2,50\n1800,50\n"))
    VideoCounter(camera=cam, telemetry=sec, fps=30.0, duration_s=2.0)


def test_predict_video_passes_the_video_duration(tmp_path) -> None:
    import cv2

    from dotloc.inference.predict_files import predict_video

    video = tmp_path / "clip.mp4"
    writer = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*"mp4v"), 10.0, (64, 36))
    for _ in range(20):
        writer.write(np.zeros((36, 64, 3), np.uint8))
    writer.release()
    tel = read_telemetry(_ms_log(tmp_path))
    with pytest.raises(DataError, match=r"video lasts 2 s"):
        predict_video(
            lambda frames: [np.zeros((0, 3))] * len(frames),
            video,
            tmp_path / "out",
            camera=PinholeCamera.dji_mini_2(),
            telemetry=tel,
            write_video=False,
            progress=False,
        )


def test_unit_of_the_wrong_kind_is_refused(tmp_path) -> None:
    with pytest.raises(DataError, match=r"'height\(ms\)' has unit 'ms', which is not a length"):
        read_telemetry(_csv(tmp_path, "time_s,height(ms)\n0,50\n"))
    with pytest.raises(DataError, match=r"'time\(ft\)' has unit 'ft', which is not a time"):
        read_telemetry(_csv(tmp_path, "time(ft),rel_alt\n0,50\n"))


# -- item 11: SRT FrameCnt restarting mid-file ----------------------------------------------


def _srt(blocks: list[tuple[float, int, float]]) -> str:
    """SRT text of (start seconds, FrameCnt, rel_alt) blocks, each 1/30 s long."""

    def stamp(t: float) -> str:
        ms = round(t * 1000)
        return f"00:{ms // 60000:02d}:{ms // 1000 % 60:02d},{ms % 1000:03d}"

    return "\n".join(
        f"{i + 1}\n{stamp(t)} --> {stamp(t + 1 / 30)}\n"
        f"FrameCnt: {cnt}, DiffTime: 33ms\n[rel_alt: {alt:.1f} abs_alt: 300.0]\n"
        for i, (t, cnt, alt) in enumerate(blocks)
    )


def test_srt_framecnt_restart_places_frames_by_time_and_says_so() -> None:
    blocks = [(i / 30, (i % 3) + 1, 40.0 + i) for i in range(6)]  # FrameCnt 1 2 3 1 2 3
    tel = parse_srt(_srt(blocks))
    assert tel.frame is None
    assert any("FrameCnt restarts at block 4 (3 -> 1)" in n for n in tel.notes)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # every frame lies inside the span
        poses = tel.poses_at_frames(np.arange(6), fps=30.0)
    assert [p.altitude_m for p in poses] == pytest.approx([40, 41, 42, 43, 44, 45], abs=0.05)


def test_srt_frame_numbers_not_starting_at_the_video_start_are_not_trusted() -> None:
    blocks = [(i / 30, 3601 + i, 40.0 + i) for i in range(4)]  # FrameCnt of a longer clip
    tel = parse_srt(_srt(blocks))
    assert tel.frame is None and any("FrameCnt starts at 3601" in n for n in tel.notes)
    assert tel.poses_at_frames([2], fps=30.0)[0].altitude_m == pytest.approx(42.0, abs=0.05)


def test_srt_times_going_back_are_refused_naming_the_block() -> None:
    blocks = [(0.0, 1, 40.0), (1 / 30, 2, 41.0), (0.0, 1, 90.0), (1 / 30, 2, 91.0)]
    with pytest.raises(DataError, match=r"block 3 starts at 0.000 s, before block 2"):
        parse_srt(_srt(blocks))


def test_csv_frame_numbers_that_repeat_are_refused(tmp_path) -> None:
    with pytest.raises(DataError, match=r"line 4: column 'frame' is not increasing: frame 0 comes after frame 30"):
        read_telemetry(_csv(tmp_path, "time_s,frame,rel_alt\n0,0,40\n1,30,41\n2,0,42\n"))
    with pytest.raises(DataError, match=r"line 4: column 'frame' is not increasing"):
        read_telemetry(_csv(tmp_path, "frame,rel_alt\n0,40\n30,41\n30,42\n"))


# -- the import circle video/srt.py <-> video/telemetry.py --------------------------------


def _imports(path: Path) -> set[str]:
    """dotloc.video modules imported anywhere in ``path`` (functions included)."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module:
            out.add(node.module)
        elif isinstance(node, ast.Import):
            out.update(alias.name for alias in node.names)
    return {m.rsplit(".", 1)[-1] for m in out if m.startswith("dotloc.video.")}


def test_the_video_package_has_no_import_cycle() -> None:
    graph = {p.stem: _imports(p) for p in VIDEO_PACKAGE.glob("*.py") if p.stem != "__init__"}
    state: dict[str, int] = {}

    def visit(node: str, trail: list[str]) -> None:
        if state.get(node) == 2:
            return
        assert state.get(node) != 1, f"import cycle: {' -> '.join([*trail, node])}"
        state[node] = 1
        for dep in sorted(graph.get(node, ())):
            visit(dep, [*trail, node])
        state[node] = 2

    for module in sorted(graph):
        visit(module, [])
