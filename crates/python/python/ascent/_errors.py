"""The exception raised for bad input (docs/python.md, "Errors")."""

from __future__ import annotations


class ProblemError(ValueError):
    """Bad input: a problem, guess, sweep or analysis that cannot be used.

    ``str(error)`` is the message the ``ascent`` command line prints for the same input.

    Attributes:
        path: the field, as the CLI names it (``"dynamics.h"``, ``"final.V.value"``,
            ``"/cases/3/model/parameters/cowl_lip_height_ft"``); empty when the error is
            not about one field.
        file: the file the error is in; empty for a problem given as a dict or JSON text.
        message: what is wrong and how to fix it, without the file and field.
    """

    def __init__(self, text: str, path: str = "", file: str = "", message: str = "") -> None:
        super().__init__(text)
        self.path = path
        self.file = file
        self.message = message or text
