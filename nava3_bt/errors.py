"""Errors a user can cause: the CLI prints them as one line, without a traceback."""


class UserError(Exception):
    """A problem with the user's input (file, option, instruction) that names what is wrong."""


class WorldError(UserError):
    """A world file that cannot be loaded: names the file, the key or line, and the problem."""


class MapError(UserError):
    """A map or map directory that cannot be read or written as asked."""
