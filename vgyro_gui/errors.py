"""Errors a user can act on. Their message is shown as is: one line in the CLI, a dialog in the GUI."""


class VgyroError(Exception):
    """Base of the errors whose message is meant for the user, not a developer."""


class DataError(VgyroError):
    """A recording or parameter file cannot be used: the message names the file, line and problem."""


class DeviceError(VgyroError):
    """A serial port or device cannot be opened or read: the message names the port and the problem."""
