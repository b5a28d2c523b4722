"""Telemetry: DJI SRT subtitles in each family of formats, flight-log CSVs, interpolation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from dotloc.errors import DataError
from dotloc.video.srt import parse_srt, parse_srt_block
from dotloc.video.telemetry import Telemetry, read_telemetry

# (a) Mini 3 / Air 2S / Mavic 3 style: one block per frame, bracketed fields, rel_alt + abs_alt.
SRT_BRACKETS = """1
00:00:00,000 --> 00:00:00,033
<font size="28">FrameCnt: 1, DiffTime: 33ms
2023-05-14 10:21:33.123
[iso: 100] [shutter: 1/1000.0] [fnum: 2.8] [ev: 0] [ct: 5600] [color_md: default] [focal_len: 24.00] [latitude: 50.061432] [longitude: 19.937412] [rel_alt: 60.200 abs_alt: 275.512] [gb_yaw: 12.5 gb_pitch: -90.0 gb_roll: 0.0] </font>

2
00:00:00,033 --> 00:00:00,066
<font size="28">FrameCnt: 2, DiffTime: 33ms
2023-05-14 10:21:33.156
[iso: 100] [shutter: 1/1000.0] [fnum: 2.8] [ev: 0] [ct: 5600] [color_md: default] [focal_len: 24.00] [latitude: 50.061442] [longitude: 19.937402] [rel_alt: 60.300 abs_alt: 275.612] [gb_yaw: 13.5 gb_pitch: -89.0 gb_roll: 0.0] </font>

"""

# (a') Mini 2 / Air 2 firmware: spaces before colons, 'longtitude', '[altitude: ...]', CRLF.
SRT_MINI2 = (
    "1\r\n00:00:00,000 --> 00:00:00,041\r\n"
    '<font size="36">FrameCnt : 1, DiffTime : 41ms\r\n'
    "2021-09-05 11:32:14,218,734\r\n"
    "[iso : 100] [shutter : 1/1250.0] [fnum : 280] [ev : 0] [ct : 5500] [color_md : default] "
    "[focal_len : 240] [latitude : 0.000000] [longtitude : 0.000000] "
    "[altitude: 58.900000] </font>\r\n"
    "\r\n"
    "2\r\n00:00:00,041 --> 00:00:00,083\r\n"
    '<font size="36">FrameCnt : 2, DiffTime : 42ms\r\n'
    "2021-09-05 11:32:14,260,112\r\n"
    "[iso : 100] [shutter : 1/1250.0] [fnum : 280] [ev : 0] [ct : 5500] [color_md : default] "
    "[focal_len : 240] [latitude : 50.064321] [longtitude : 19.944512] "
    "[altitude: 59.100000] </font>\r\n"
)

# (b) Phantom 4 style: one block per second, HOME / GPS(lon,lat,sats) / BAROMETER lines.
SRT_PHANTOM = """1
00:00:00,000 --> 00:00:01,000
HOME(19.943100,50.063900) 2019.07.14 10:12:05
GPS(19.944512,50.064321,17) BAROMETER:45.3
ISO:100 Shutter:1000 EV:0 Fnum:F2.8

2
00:00:01,000 --> 00:00:02,000
HOME(19.943100,50.063900) 2019.07.14 10:12:06
GPS(19.944612,50.064421,17) BAROMETER:46.1
ISO:100 Shutter:1000 EV:0 Fnum:F2.8
"""

# (b') the same family with an 'H 12.3m' height.
SRT_PHANTOM_H = """1
00:00:00,000 --> 00:00:01,000
GPS(19.944512,50.064321,18) H 31.5m  D 12.0m

2
00:00:01,000 --> 00:00:02,000
GPS(19.944512,50.064421,18) H 32.0m  D 13.1m
"""

# (c) Mavic Pro / Mavic 2 style: one comma-separated line per block.
SRT_MAVIC = """1
00:00:00,000 --> 00:00:01,000
F/2.8, SS 1000, ISO 100, EV 0, DZOOM 1.000, GPS (19.9374, 50.0614, 20), D 12.30m, H 45.60m, H.S 2.10m/s, V.S 0.00m/s

2
00:00:01,000 --> 00:00:02,000
F/2.8, SS 1000, ISO 100, EV 0, DZOOM 1.000, GPS (19.9376, 50.0615, 20), D 14.80m, H 46.20m, H.S 2.30m/s, V.S 0.60m/s

3
00:00:02,000 --> 00:00:03,000
F/2.8, SS 800, ISO 100, EV 0, DZOOM 1.000, GPS (19.9378, 50.0616, 21), D 17.10m, H 46.80m, H.S 2.20m/s, V.S 0.60m/s
"""


def test_srt_brackets_with_gimbal() -> None:
    tel = parse_srt(SRT_BRACKETS)
    assert np.allclose(tel.time_s, [0.0, 0.033])
    assert np.allclose(tel.lat, [50.061432, 50.061442]) and np.allclose(
        tel.lon, [19.937412, 19.937402]
    )
    assert np.allclose(tel.rel_alt, [60.2, 60.3])  # rel_alt, not abs_alt
    assert np.allclose(tel.gimbal_pitch, [-90.0, -89.0]) and np.allclose(tel.yaw, [12.5, 13.5])
    assert list(tel.frame) == [0, 1]
    assert tel.notes == []


def test_srt_mini2_altitude_misspelling_and_no_fix() -> None:
    tel = parse_srt(SRT_MINI2, default_pitch=-80.0, default_yaw=45.0)
    assert np.allclose(tel.time_s, [0.0, 0.041])
    assert np.allclose(tel.rel_alt, [58.9, 59.1])
    # 0, 0 is "no GPS fix yet", not a position.
    assert math.isnan(tel.lat[0]) and math.isnan(tel.lon[0])
    assert tel.lat[1] == pytest.approx(50.064321) and tel.lon[1] == pytest.approx(19.944512)
    # No gimbal fields in these SRTs: defaults, and notes that say so.
    assert np.all(tel.gimbal_pitch == -80.0) and np.all(tel.yaw == 45.0)
    notes = " | ".join(tel.notes)
    assert "gimbal pitch = -80.0" in notes and "yaw = 45.0" in notes
    assert "altitude" in notes and "no GPS fix" in notes


def test_srt_phantom_gps_and_barometer() -> None:
    tel = parse_srt(SRT_PHANTOM)
    assert np.allclose(tel.time_s, [0.0, 1.0])
    # GPS(lon, lat, n): longitude first, HOME() is not the drone.
    assert np.allclose(tel.lon, [19.944512, 19.944612]) and np.allclose(
        tel.lat, [50.064321, 50.064421]
    )
    assert np.allclose(tel.rel_alt, [45.3, 46.1])
    assert np.all(tel.gimbal_pitch == -90.0)
    assert tel.frame is None
    h = parse_srt(SRT_PHANTOM_H)
    assert np.allclose(h.rel_alt, [31.5, 32.0]) and np.allclose(h.lat, [50.064321, 50.064421])


def test_srt_mavic_comma_line() -> None:
    tel = parse_srt(SRT_MAVIC)
    assert np.allclose(tel.time_s, [0, 1, 2])
    assert np.allclose(tel.lon, [19.9374, 19.9376, 19.9378]) and np.allclose(
        tel.lat, [50.0614, 50.0615, 50.0616]
    )
    # H is the height; D (distance from home) and H.S (horizontal speed) are not.
    assert np.allclose(tel.rel_alt, [45.6, 46.2, 46.8])
    assert parse_srt_block("GPS (1.0, 2.0, 3), D 9.0m, H.S 4.0m/s, H 7.5m")["h"] == 7.5


def test_srt_errors(tmp_path) -> None:
    with pytest.raises(DataError, match="block 1 has no"):
        parse_srt("1\nnot a time line\nGPS(1,2,3) H 3m\n")
    with pytest.raises(DataError, match="no relative-altitude"):
        parse_srt("1\n00:00:00,000 --> 00:00:01,000\n[latitude: 50.0] [longitude: 19.0]\n")
    path = tmp_path / "DJI_0001.SRT"
    path.write_text(SRT_MAVIC)
    assert len(read_telemetry(path)) == 3


def test_srt_interpolated_to_frames_by_time(tmp_path) -> None:
    path = tmp_path / "DJI_0002.srt"
    path.write_text(SRT_MAVIC)
    poses = read_telemetry(path).poses_at_frames([0, 15, 30, 60], fps=30.0)
    assert [p.altitude_m for p in poses] == pytest.approx([45.6, 45.9, 46.2, 46.8])
    assert poses[1].lat == pytest.approx(50.06145) and poses[1].lon == pytest.approx(19.9375)


def test_csv_canonical_columns(tmp_path) -> None:
    path = tmp_path / "tel.csv"
    path.write_text(
        "time_s,lat,lon,rel_alt,gimbal_pitch,yaw\n"
        "0,50.0,19.0,40,-90,350\n"
        "1,50.001,19.002,42,-80,10\n"
    )
    tel = read_telemetry(path)
    assert tel.notes == []
    pose = tel.poses_at([0.5])[0]
    assert pose.altitude_m == pytest.approx(41.0) and pose.pitch_deg == pytest.approx(-85.0)
    assert pose.lat == pytest.approx(50.0005) and pose.lon == pytest.approx(19.001)
    # Yaw interpolates across north (350 -> 10 passes 0, not 180).
    assert pose.yaw_deg == pytest.approx(0.0, abs=1e-9)
    with pytest.warns(UserWarning, match="outside its span"):
        late = tel.poses_at([5.0])[0]
    assert late.altitude_m == 42.0


def test_csv_airdata_aliases_units_and_recording_start(tmp_path) -> None:
    path = tmp_path / "airdata.csv"
    path.write_text(
        "time(millisecond),datetime(utc),latitude,longitude,height_above_takeoff(feet),"
        "altitude_above_seaLevel(feet),compass_heading(degrees),pitch(degrees),"
        "gimbal_heading(degrees),gimbal_pitch(degrees),isVideo\n"
        "0,2023-05-14 10:21:30,50.0,19.0,100,900,90,-3,95,-90,0\n"
        "1000,2023-05-14 10:21:31,50.0,19.0,110,910,90,-3,95,-85,1\n"
        "2000,2023-05-14 10:21:32,50.0,19.0,120,920,90,-3,96,-80,1\n"
    )
    tel = read_telemetry(path)
    assert np.allclose(tel.time_s, [-1.0, 0.0, 1.0])  # 0 = recording start
    assert np.allclose(tel.rel_alt, [30.48, 33.528, 36.576])  # feet -> metres, take-off height
    assert np.allclose(tel.yaw, [95, 95, 96])  # gimbal heading preferred to the compass
    assert np.allclose(tel.gimbal_pitch, [-90, -85, -80])  # not the aircraft's pitch
    assert any("recording 0 starts at 0" in n for n in tel.notes)
    raw = read_telemetry(path, recording=None)
    assert np.allclose(raw.time_s, [0, 1, 2])


def test_csv_dji_flight_record_and_frame_index(tmp_path) -> None:
    path = tmp_path / "flightrecord.csv"
    path.write_text(
        "OSD.flyTime [s],OSD.latitude,OSD.longitude,OSD.height [ft],OSD.yaw,GIMBAL.pitch\n"
        "10.0,50.0,19.0,164.042,-170,-60\n"
        "10.5,50.0,19.0,164.042,170,-60\n"
    )
    tel = read_telemetry(path, recording=None)
    assert np.allclose(tel.rel_alt, 50.0, atol=1e-3)
    assert abs(tel.poses_at([10.25])[0].yaw_deg) == pytest.approx(180.0)  # -170 -> 170 via south
    frames = tmp_path / "frames.csv"
    frames.write_text("frame,rel_alt\n0,30\n10,40\n")
    tel = read_telemetry(frames)
    assert tel.poses_at_frames([5], fps=25.0)[0].altitude_m == pytest.approx(35.0)
    notes = " | ".join(tel.notes)
    assert "pitch = -90.0" in notes and "latitude/longitude" in notes
    assert not tel.poses_at_frames([5], fps=25.0)[0].has_gps


def test_csv_errors_name_the_problem(tmp_path) -> None:
    path = tmp_path / "t.csv"
    path.write_text("lat,lon,rel_alt\n1,2,3\n")
    with pytest.raises(DataError, match="no time or frame column"):
        read_telemetry(path)
    path.write_text("time_s,lat,lon\n0,1,2\n")
    with pytest.raises(DataError, match="rel_alt"):
        read_telemetry(path)
    path.write_text("time_s,rel_alt\n0,30\n1,abc\n")
    with pytest.raises(DataError, match=r"line 3: column 'rel_alt' holds 'abc'"):
        read_telemetry(path)
    path.write_text("time_s,rel_alt(furlongs)\n0,30\n")
    with pytest.raises(DataError, match="unknown unit 'furlongs'"):
        read_telemetry(path)
    with pytest.raises(DataError, match="unknown extension"):
        (tmp_path / "t.kml").write_text("x")
        read_telemetry(tmp_path / "t.kml")
    with pytest.raises(DataError, match="holds no samples"):
        Telemetry(np.zeros(0), np.zeros(0), np.zeros(0), np.zeros(0), np.zeros(0), np.zeros(0))
