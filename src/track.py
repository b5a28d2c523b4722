"""Track people through drone video and count the distinct people of a flight.

    python src/track.py ckpt=model.ckpt input=flight.mp4
    python src/track.py ckpt=model.ckpt input=data/flights/0003 tracker=dotloc_plus
    python src/track.py baseline=blob input=frames/ tracker=norfair
    python src/track.py detections=simulated input=data/flights tracker=dotloc_plus

``input`` is a video, a folder of frames, a MOTChallenge sequence folder (``img1/`` +
``seqinfo.ini``; a synthetic flight from ``python -m dotloc.data.synthetic.flights`` or an
UP-COUNT-TRACK sequence) or a folder of them. Writes into ``out`` (default:
logs/track/runs/<date>_<time>): ``tracks/<seq>.txt`` in the MOTChallenge format (score them
with ``src/eval_tracks.py tracks=<out>/tracks gt=...``), per sequence the outputs of the video
counter (``<seq>/annotated.mp4``, ``positions.csv`` / ``.geojson``, ``crossings.csv`` /
``.geojson``), ``summary.json`` (people per flight, ms per frame) and, when the input has
ground truth, ``metrics.json`` + ``per_sequence.csv``. ``tracker=`` picks conf/tracker/*.yaml.

The program is dotloc.entry_points.track, installed as dotloc-track.
"""

from dotloc.entry_points.track import main

if __name__ == "__main__":
    main()
