"""The read-only corner mapping that the per-corner result sets share (the histograms, their
comparison, the travel histograms): ``result["FL"]``, ``list(result)``, ``len(result)``."""

from __future__ import annotations

from collections.abc import Mapping


class CornerMapping(Mapping):
    """Mapping corner -> per-corner result over the ``corners`` dict of a (frozen dataclass)
    result set; an unknown corner's ``KeyError`` names the corners it has.

    Examples
    --------
    >>> from dataclasses import dataclass
    >>> @dataclass(frozen=True)
    ... class PerCorner(CornerMapping):
    ...     corners: dict
    >>> r = PerCorner({"FL": 1.0, "FR": 2.0})
    >>> list(r), len(r), r["FR"]
    (['FL', 'FR'], 2, 2.0)
    >>> r["RL"]
    Traceback (most recent call last):
    ...
    KeyError: "no corner 'RL'; have ['FL', 'FR']"
    """

    corners: dict

    def __getitem__(self, key):
        try:
            return self.corners[key]
        except KeyError:
            raise KeyError(f"no corner {key!r}; have {list(self.corners)}") from None

    def __iter__(self):
        return iter(self.corners)

    def __len__(self):
        return len(self.corners)
