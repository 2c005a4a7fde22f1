"""Read an MCAP recording written by :class:`~simulator.recording.mcap_sink.McapSink` back into
arrays.

The file is read record by record from its start, so a file cut off by a crash (no summary, no
footer, a partial last chunk) gives every frame of its complete chunks; a frame is kept only
when its transform, scene and scalars messages all arrived. Chunk CRCs are checked.
"""

from __future__ import annotations

import json
import struct
from collections import defaultdict
from pathlib import Path

import numpy as np
from mcap.exceptions import EndOfFile, McapError
from mcap.records import Channel, Footer, Message, Metadata
from mcap.stream_reader import StreamReader

from .frames import Frame, FrameError, RootLocus
from .mcap_sink import AIRCRAFT_TOPIC, BODY_TOPIC, METADATA_NAME, ROOT_LOCUS_TOPIC, SCALARS_TOPIC
from .recording import Recording, RecordingReadError, stack_frames

_FRAME_TOPICS = (BODY_TOPIC, AIRCRAFT_TOPIC, SCALARS_TOPIC)


def _xyz(points: list[dict]) -> np.ndarray:
    return np.array([[p["x"], p["y"], p["z"]] for p in points], dtype=float).reshape(-1, 3)


def _frame(ns: int, body: dict, scene: dict, scalars: dict) -> Frame:
    r, t = body["rotation"], body["translation"]
    beams, surface = {}, None
    for entity in scene["entities"]:
        if entity["id"].startswith("beam/"):
            beams[entity["id"][len("beam/"):]] = _xyz(entity["lines"][0]["points"])
        elif entity["id"] == "surface":
            surface = entity["triangles"][0]
    if surface is None:
        raise FrameError("scene update without the surface entity")
    return Frame(
        time=ns / 1e9, body_position=[t["x"], t["y"], t["z"]], body_attitude=[r["x"], r["y"], r["z"], r["w"]],
        beam_names=tuple(beams), beam_nodes=tuple(beams.values()), surface_vertices=_xyz(surface["points"]),
        surface_triangles=np.array(surface["indices"], dtype=np.int64).reshape(-1, 3), scalars=scalars,
    )


def _root_locus(message: dict) -> RootLocus:
    branches = message["branches"]
    lam = np.array([np.array(b["real_per_s"]) + 1j * np.array(b["imag_per_s"]) for b in branches]).T
    return RootLocus(message["speed_m_s"], lam.reshape(len(message["speed_m_s"]), len(branches)),
                     tuple(b["name"] for b in branches))


def read_mcap(path: str | Path) -> Recording:
    """Every complete frame, the root locus and the metadata of the MCAP recording ``path``."""
    path = Path(path)
    src = str(path)
    topics: dict[int, str] = {}
    messages: dict[int, dict[str, dict]] = defaultdict(dict)
    metadata: dict[str, str] = {}
    locus = None
    complete = False
    try:
        with open(path, "rb") as f:
            for record in StreamReader(f, validate_crcs=True).records:
                if isinstance(record, Channel):
                    topics[record.id] = record.topic
                elif isinstance(record, Message):
                    topic = topics.get(record.channel_id)
                    if topic == ROOT_LOCUS_TOPIC:
                        locus = _root_locus(json.loads(record.data))
                    elif topic in _FRAME_TOPICS:
                        messages[record.log_time][topic] = json.loads(record.data)
                elif isinstance(record, Metadata) and record.name == METADATA_NAME:
                    metadata = dict(record.metadata)
                elif isinstance(record, Footer):
                    complete = True
    except EndOfFile:
        complete = False
    except OSError as exc:
        raise RecordingReadError(f"{src}: cannot be read ({exc.strerror or exc})") from None
    except (McapError, ValueError, KeyError, struct.error) as exc:
        raise RecordingReadError(f"{src}: not a readable MCAP recording ({' '.join(str(exc).split()) or type(exc).__name__})") from None
    if not metadata and not messages:
        cut = "" if complete else "; the file ends early"
        raise RecordingReadError(f"{src}: not a flexwing MCAP recording (no '{METADATA_NAME}' metadata, no frames{cut})")
    frames = []
    try:
        for ns in sorted(messages):
            m = messages[ns]
            if all(t in m for t in _FRAME_TOPICS):
                frames.append(_frame(ns, m[BODY_TOPIC], m[AIRCRAFT_TOPIC], m[SCALARS_TOPIC]))
    except (KeyError, IndexError, TypeError, FrameError) as exc:
        raise RecordingReadError(f"{src}: a frame message is malformed ({' '.join(str(exc).split())})") from None
    return stack_frames(src, frames, locus, metadata, complete)
