"""Episode recordings: MCAP files for Foxglove (and an optional rosbag2 export), or served live.

``recorder.Recorder`` holds the channels over any ``sinks.MessageSink``: ``mcap_writer.McapRecorder``
writes a file, ``live.LiveRecorder`` serves a Foxglove WebSocket (the ``live`` extra), both at once
through ``sinks.TeeSink``.

Needs the ``record`` extra (mcap, mcap-protobuf-support, foxglove-schemas-protobuf); import this
package only when recording is asked for. No pybullet here: a real robot's adapter can record too.
"""
