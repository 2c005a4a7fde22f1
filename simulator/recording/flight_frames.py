"""Frames of a time-domain run: the aircraft deformed and posed by the outputs of the flight
model about its trim.

The structure is the trim's shape plus the elastic coordinates' motion: node translations
``u = u_trim + Psi_u q`` and rotations ``R = exp([Psi_r q]x) R_trim``, with ``Psi`` the
elastic columns of the flight model's trial motion (:func:`simulator.stability.flight_coordinates.rom_kinematics`
about the same trim) and ``q`` the outputs ``q[1] ... q[m]``.  The body pose follows the rigid
outputs in the axes of the trimmed level flight (moving with it at the trim speed, x aft, z up):
a rotation about y by the pitch attitude (the trim's angle of attack plus the perturbation;
nose up positive) about the reference point, lifted by the altitude change.

Scalars: every output of the model under a name that carries its unit (``tip_deflection_m``,
``pitch_rate_rad_s``, ``q_1``, ...) and the inputs ``elevon_rad`` and ``gust_m_s``.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from .frames import Frame
from .static_chain import AircraftGeometry, aircraft_frame

__all__ = ["FlightShapes", "scalar_name", "flight_frame", "plot_groups"]

INPUT_SCALARS = ("elevon_rad", "gust_m_s")


def scalar_name(name: str, unit: str) -> str:
    """The recording's scalar name of a model output: ``q[1]`` -> ``q_1``, unit appended
    (``rad/s`` -> ``_rad_s``; none for a dimensionless output)."""
    base = re.sub(r"\W+", "_", name).strip("_")
    suffix = "" if unit in ("1", "") else "_" + re.sub(r"\W+", "_", unit).strip("_")
    return base + suffix


@dataclass(frozen=True)
class FlightShapes:
    """What turns the outputs of one flight model into frames.

    geometry        : the aircraft's stick and lattice (drawing)
    trim_displacement : (n_nodes, 3) m, trim_rotation (n_nodes, 3, 3): the trimmed shape
    elastic         : (6 n_nodes, m) node translations [m] and spins [rad] per elastic coordinate
    reference_point : (3,) m, origin of the pitch rotation
    altitude        : m, the trim's (the altitude output's offset)
    """

    geometry: AircraftGeometry
    trim_displacement: np.ndarray
    trim_rotation: np.ndarray
    elastic: np.ndarray
    reference_point: np.ndarray
    altitude: float

    def structure(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Node translations (n_nodes, 3) [m] and rotations (n_nodes, 3, 3) at elastic
        coordinates ``q`` (m,)."""
        motion = (self.elastic @ np.asarray(q, dtype=float)).reshape(-1, 6)
        spin = Rotation.from_rotvec(motion[:, 3:]).as_matrix()
        return self.trim_displacement + motion[:, :3], spin @ self.trim_rotation


def flight_frame(shapes: FlightShapes, time: float, outputs: Mapping[str, float], units: Mapping[str, str],
                 n_elastic: int, inputs: Sequence[float]) -> Frame:
    """The frame at ``time`` [s] of the model outputs ``outputs`` (model output name -> value,
    with ``pitch_angle`` [rad], ``altitude`` [m] and ``q[1]`` ... ``q[n_elastic]``; ``units``:
    output name -> unit), scalars under their recording names (:func:`scalar_name`);
    ``inputs``: elevon [rad], gust [m/s]."""
    q = np.array([outputs[f"q[{i + 1}]"] for i in range(n_elastic)])
    u, rot = shapes.structure(q)
    theta = outputs["pitch_angle"]
    attitude = Rotation.from_rotvec([0.0, theta, 0.0])
    r = shapes.reference_point
    position = r - attitude.apply(r) + np.array([0.0, 0.0, outputs["altitude"] - shapes.altitude])
    scalars = {scalar_name(name, units[name]): value for name, value in outputs.items()}
    scalars.update(zip(INPUT_SCALARS, (float(v) for v in inputs)))
    return aircraft_frame(shapes.geometry, u, rot, time, scalars, body_position=position,
                          body_attitude=attitude.as_quat())


def plot_groups(names: Sequence[str]) -> dict[str, tuple[str, ...]]:
    """The viewer's plots of a time-domain run's scalars (recording names): tip, attitude,
    load factor, elastic coordinates, inputs."""
    groups = {
        "tip deflection [m]": ("tip_deflection_m",),
        "pitch attitude and angle of attack [rad]": ("pitch_angle_rad", "angle_of_attack_rad"),
        "load factor": ("load_factor",),
        "elastic coordinates": tuple(n for n in names if re.fullmatch(r"q_\d+", n)),
        "inputs": INPUT_SCALARS,
    }
    return {title: tuple(n for n in group if n in names) for title, group in groups.items()
            if any(n in names for n in group)}
