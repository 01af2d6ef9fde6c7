"""Serial ports: the list of ports on this machine and the settings to open one with."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import serial
from serial.tools import list_ports

from vgyro_gui.errors import DataError

BYTESIZES = (5, 6, 7, 8)
#: parity name -> pyserial constant
PARITIES = {"none": serial.PARITY_NONE, "even": serial.PARITY_EVEN, "odd": serial.PARITY_ODD,
            "mark": serial.PARITY_MARK, "space": serial.PARITY_SPACE}  # fmt: skip
STOPBITS = (1.0, 1.5, 2.0)


@dataclass(frozen=True)
class PortSettings:
    """How to open a serial port.

    Attributes
    ----------
    baud : int
        Baud rate, bit/s (ignored by pseudo-terminals and USB CDC devices).
    bytesize : int
        Data bits: 5, 6, 7 or 8.
    parity : str
        "none", "even", "odd", "mark" or "space".
    stopbits : float
        1, 1.5 or 2.
    rtscts : bool
        Hardware (RTS/CTS) flow control.
    xonxoff : bool
        Software (XON/XOFF) flow control.
    """

    baud: int = 115200
    bytesize: int = 8
    parity: str = "none"
    stopbits: float = 1.0
    rtscts: bool = False
    xonxoff: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.baud, int) or self.baud <= 0:
            raise DataError(f"port settings: baud rate must be a positive integer, got {self.baud!r}")
        if self.bytesize not in BYTESIZES:
            raise DataError(f"port settings: data bits must be one of {BYTESIZES}, got {self.bytesize!r}")
        if self.parity not in PARITIES:
            raise DataError(f"port settings: parity must be one of {sorted(PARITIES)}, got {self.parity!r}")
        if self.stopbits not in STOPBITS:
            raise DataError(f"port settings: stop bits must be 1, 1.5 or 2, got {self.stopbits!r}")

    def serial_kwargs(self) -> dict[str, Any]:
        """Keyword arguments for ``serial.Serial`` (without the port and the timeout)."""
        stopbits = {1.0: serial.STOPBITS_ONE, 1.5: serial.STOPBITS_ONE_POINT_FIVE, 2.0: serial.STOPBITS_TWO}
        return {
            "baudrate": self.baud,
            "bytesize": self.bytesize,
            "parity": PARITIES[self.parity],
            "stopbits": stopbits[self.stopbits],
            "rtscts": self.rtscts,
            "xonxoff": self.xonxoff,
        }

    def to_dict(self) -> dict[str, Any]:
        """The settings as JSON-ready values (for a recording's sidecar)."""
        return asdict(self)


@dataclass(frozen=True)
class PortInfo:
    """One serial port found on this machine.

    Attributes
    ----------
    device : str
        The path to open, e.g. ``/dev/ttyACM0`` or ``COM3``.
    description : str
        What the system calls it (product name for USB devices, else "n/a").
    hwid : str
        Hardware identification string, e.g. ``USB VID:PID=2341:0043 SER=...``.
    vid, pid : int or None
        USB vendor and product IDs (None for non-USB ports).
    serial_number, manufacturer : str or None
        As reported by USB devices.
    """

    device: str
    description: str
    hwid: str
    vid: int | None
    pid: int | None
    serial_number: str | None
    manufacturer: str | None

    @property
    def label(self) -> str:
        """One line for a port menu: path, description and VID:PID when known."""
        ids = f" [{self.vid:04X}:{self.pid:04X}]" if self.vid is not None and self.pid is not None else ""
        return f"{self.device} - {self.description}{ids}"


def available_ports() -> list[PortInfo]:
    """The serial ports on this machine, sorted by path (USB ones with their VID/PID)."""
    found = [
        PortInfo(
            device=p.device,
            description=p.description or "n/a",
            hwid=p.hwid or "n/a",
            vid=p.vid,
            pid=p.pid,
            serial_number=p.serial_number,
            manufacturer=p.manufacturer,
        )
        for p in list_ports.comports()
    ]
    return sorted(found, key=lambda info: info.device)
