"""What a run shows: its learning curve (curve.py) and Rerun recordings (rerun_recorder.py)."""

RERUN_MODES = ("off", "save", "spawn", "connect", "serve")  # the recorder's modes (rerun=...)
RECORDING_FILE = "recording.rrd"  # in a run folder; a resumed run's later pieces: recording.from-<g>.rrd
