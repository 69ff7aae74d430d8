"""Devices that must be released: `close()` plus use as a context manager."""

from __future__ import annotations

import abc
from types import TracebackType
from typing import TypeVar

_T = TypeVar("_T", bound="Closeable")


class Closeable(abc.ABC):
    @abc.abstractmethod
    def close(self) -> None:
        """Release the device (a base also stops); safe to call twice."""

    def __enter__(self: _T) -> _T:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()
