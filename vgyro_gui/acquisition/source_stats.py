"""What a serial reader has seen: its counters (:class:`SourceStats`) and whether the bytes that arrive
are frames (:class:`LinkDiagnosis`), for the status panel, the recorder's sidecar and ``vgyro record``.
"""

from __future__ import annotations

from dataclasses import dataclass

from vgyro_gui.acquisition.ring_buffer import ReconnectGap


@dataclass(frozen=True)
class SourceStats:
    """What a reader has seen since it started.

    Attributes
    ----------
    state : str
        "connecting", "connected", "reconnecting" or "stopped".
    frames : int
        Intact frames parsed.
    dropped : int
        Sequence numbers that never arrived intact (from the sequence counter, across reconnections).
    parse_errors, checksum_errors : int
        As counted by the wire-format parsers.
    reconnects : int
        Times the port came back after vanishing.
    rate_hz : float
        Frames per second over the last couple of seconds (0 before two reads).
    gaps : tuple of ReconnectGap
        The interruptions, in order.
    glitches, intruders, device_time_rejected : int
        Frames whose counter ran ahead of host time (placed by host time), frames dropped as not the
        device's (a junk line that parsed), device time stamps not used (see
        :mod:`vgyro_gui.acquisition.time_base`).
    flushed_bytes, backlog_frames : int
        Bytes that had queued on the port before it was opened, thrown away unread, and frames that
        came in the backlog's burst right after
        (:meth:`~vgyro_gui.acquisition.serial_source.SerialSource.start`): neither frames, nor a rate,
        nor drops.
    lost_bytes, reader_restarts : int
        With ``drain``: bytes the shared ring had no room for (their frames are also dropped), and
        times the process reading the port died and was replaced.
    """

    state: str
    frames: int
    dropped: int
    parse_errors: int
    checksum_errors: int
    reconnects: int
    rate_hz: float
    gaps: tuple[ReconnectGap, ...]
    glitches: int = 0
    intruders: int = 0
    device_time_rejected: int = 0
    flushed_bytes: int = 0
    backlog_frames: int = 0
    lost_bytes: int = 0
    reader_restarts: int = 0


@dataclass(frozen=True)
class LinkDiagnosis:
    """Whether the bytes that arrive are frames: for "connected, but nothing valid" (wrong format/baud).

    Attributes
    ----------
    bytes_received : int
        Bytes read from the port since the start.
    parsed_share : float or None
        Fraction of the bytes the parsers consumed that were part of a valid frame (None before any).
    since_bytes_s, since_frame_s : float or None
        Seconds since the last bytes and since the last valid frame arrived (None: never).
    no_valid_frames : bool
        Bytes arrived in the last :data:`~vgyro_gui.acquisition.serial_source.NO_FRAMES_S` but no valid
        frame for that long.
    """

    bytes_received: int
    parsed_share: float | None
    since_bytes_s: float | None
    since_frame_s: float | None
    no_valid_frames: bool
