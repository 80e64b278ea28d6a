"""Exception types shared by every package; the CLI turns them into exit code 2."""


class InputError(ValueError):
    """Bad user input (a spec, a parameter, a file); the message says what and where."""


class GeometryError(InputError):
    """An invalid base polygon: self-intersection, touching rings, zero area, ..."""
