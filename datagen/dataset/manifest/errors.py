"""The error of an invalid manifest, :class:`ManifestError`, which lists every problem as
``"<field path>: <reason>"``, and the problem lines of a machine error, which the parser and the
checks report at the manifest field they come from."""
from __future__ import annotations

from ...inputs import report
from ...machines.load import MachineError


class ManifestError(ValueError):
    """An invalid manifest; ``problems`` lists every problem as ``"<field path>: <reason>"``."""

    def __init__(self, problems, source: str = "manifest"):
        self.problems = list(problems)
        self.source = source
        super().__init__(report(source, self.problems))


def machine_lines(e: MachineError) -> list[str]:
    """The problems of a :class:`MachineError`, one line each."""
    text = str(e)
    if "\n  " in text:
        return text.split("\n  ")[1:]
    return [text]
