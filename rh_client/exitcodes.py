"""A command's exit statuses as one table: the code uses it by name, and the command's
docstring, its ``--help`` epilog and docs/tools.md are written from it, so the numbers a
script checks and the text a person reads cannot drift apart."""
from __future__ import annotations

from collections.abc import Iterator, Mapping


class ExitCodes(Mapping[str, int]):
    """``EXIT["not_found"]`` -> 6; rows of (name, number, what it means)."""

    def __init__(self, *rows: tuple[str, int, str]) -> None:
        self.rows = rows
        self._numbers = {name: number for name, number, _ in rows}
        if len(set(self._numbers.values())) != len(rows):
            raise ValueError("two exit statuses share a number")

    def __getitem__(self, name: str) -> int:
        return self._numbers[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._numbers)

    def __len__(self) -> int:
        return len(self._numbers)

    def sentence(self) -> str:
        """One line for ``--help``: "Exit status: 0 done, 1 ..."."""
        return "Exit status: " + ", ".join(
            "%d %s" % (number, meaning) for _, number, meaning in self.rows) + "."

    def docstring(self) -> str:
        """A docstring paragraph: one status a line."""
        return "Exit status:\n\n" + "\n".join(
            "    %d  %s" % (number, meaning) for _, number, meaning in self.rows) + "\n"

    def markdown(self) -> str:
        """A Markdown table for docs/tools.md."""
        return "| status | meaning |\n|---|---|\n" + "".join(
            "| %d | %s |\n" % (number, meaning) for _, number, meaning in self.rows)
