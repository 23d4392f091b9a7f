"""The project's exception and warning types.

Library code raises these (never a bare ValueError) so that the CLI can turn
bad input into one line and exit code 2, and a valid negative answer into
exit code 1 (DESIGN.md, conventions).
"""


class FcgraspError(Exception):
    """Base class: bad input or a request the library cannot serve (exit 2)."""


class MeshError(FcgraspError):
    """The mesh file cannot be read or is not a valid closed polyhedron."""


class InputError(FcgraspError):
    """A parameter or a JSON document is malformed or out of range."""


class FcgraspWarning(UserWarning):
    """A defect in the input that was fixed (e.g. duplicate vertices, winding)."""
