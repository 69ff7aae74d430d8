"""YAML documents checked key by key: typed getters, unknown-key hints, and errors that name
the file, line and key path (worlds, robot profiles, task files and region files use it)."""

from __future__ import annotations

import contextlib
import difflib
import math
import re
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import yaml
from shapely.geometry import Polygon

from nava3_bt.errors import UserError
from nava3_bt.limits import MAX_DOCUMENT_BYTES, MAX_DOCUMENT_DEPTH, MAX_DOCUMENT_NODES


class CheckedLoader(yaml.SafeLoader):
    """SafeLoader with limits: nesting depth while composing (PyYAML recurses and would raise
    RecursionError), and `1e300` / `1.0e9` read as numbers (YAML 1.1 wants `1.0e+9`)."""

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self._depth = 0
        self._nodes = 0

    def compose_node(self, parent: Any, index: Any) -> Any:
        self._depth += 1
        self._nodes += 1
        try:
            if self._nodes > MAX_DOCUMENT_NODES:
                raise TooLarge
            if self._depth > MAX_DOCUMENT_DEPTH:
                mark = self.peek_event().start_mark
                raise yaml.YAMLError(
                    f"line {mark.line + 1}: nested deeper than {MAX_DOCUMENT_DEPTH} levels"
                )
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1


# A private copy of the resolvers, so adding one does not change yaml.SafeLoader for others.
CheckedLoader.yaml_implicit_resolvers = {
    first: list(resolvers) for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
}
CheckedLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."),
)
_SCALARS = yaml.constructor.SafeConstructor()


class TooLarge(Exception):
    """A document that expands past MAX_DOCUMENT_NODES (aliases of aliases)."""


class Lines:
    """Line numbers of every YAML node, keyed by its key path ("objects[3].pose")."""

    def __init__(self) -> None:
        self.by_path: dict[str, int] = {}
        self.nodes = 0  # nodes converted so far, aliases expanded: bounded by the limit

    def line(self, path: str) -> int | None:
        while path:
            if path in self.by_path:
                return self.by_path[path]
            path = path.rpartition("[")[0] if path.endswith("]") else path.rpartition(".")[0]
        return self.by_path.get("")


def to_python(node: yaml.Node, path: str, lines: Lines) -> Any:
    lines.nodes += 1
    if lines.nodes > MAX_DOCUMENT_NODES:
        raise TooLarge
    lines.by_path[path] = node.start_mark.line + 1
    if isinstance(node, yaml.MappingNode):
        out: dict[str, Any] = {}
        for key_node, checkednode in node.value:
            key = str(key_node.value)
            child = f"{path}.{key}" if path else key
            if key in out:
                raise DocumentProblem(child, f"key {key!r} appears twice")
            out[key] = to_python(checkednode, child, lines)
        return out
    if isinstance(node, yaml.SequenceNode):
        return [to_python(n, f"{path}[{i}]", lines) for i, n in enumerate(node.value)]
    return _SCALARS.construct_object(node)


class DocumentProblem(Exception):
    """A problem at a key path of a document; `located_problems` turns it into one error line."""

    def __init__(self, path: str, message: str) -> None:
        super().__init__(message)
        self.path = path
        self.message = message


class Section:
    """A mapping being read: typed getters, and `done()` rejects keys nobody read."""

    def __init__(self, data: Any, path: str) -> None:
        if not isinstance(data, dict):
            raise DocumentProblem(path, f"expected a mapping, got {kind(data)}")
        self.data = data
        self.path = path
        self.seen: set[str] = set()

    def key_path(self, key: str) -> str:
        return f"{self.path}.{key}" if self.path else key

    def get(self, key: str, convert: Callable[[Any, str], Any], default: Any = ...) -> Any:
        self.seen.add(key)
        if key not in self.data:
            if default is ...:
                # A typo of a required key is likelier than an omission: say so.
                typo = difflib.get_close_matches(
                    key, [k for k in self.data if k not in self.seen], n=1
                )
                if typo:
                    raise DocumentProblem(
                        self.key_path(typo[0]), f"unknown key {typo[0]!r} (did you mean {key!r}?)"
                    )
                raise DocumentProblem(self.path, f"missing required key {key!r}")
            return default
        return convert(self.data[key], self.key_path(key))

    def done(self) -> None:
        for key in self.data:
            if key not in self.seen:
                close = difflib.get_close_matches(key, sorted(self.seen), n=1)
                hint = f" (did you mean {close[0]!r}?)" if close else ""
                known = ", ".join(sorted(self.seen))
                raise DocumentProblem(
                    self.key_path(key), f"unknown key {key!r}{hint}; known: {known}"
                )


def kind(value: Any) -> str:
    return "nothing" if value is None else type(value).__name__


def number(value: Any, path: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise DocumentProblem(path, f"expected a number, got {value!r}")
    return float(value)


def positive(value: Any, path: str) -> float:
    checked = number(value, path)
    if checked <= 0.0:
        raise DocumentProblem(path, f"must be > 0, got {value!r}")
    return checked


def non_negative(value: Any, path: str) -> float:
    checked = number(value, path)
    if checked < 0.0:
        raise DocumentProblem(path, f"must be >= 0, got {value!r}")
    return checked


def text(value: Any, path: str) -> str:
    if not isinstance(value, str) or not value.strip():
        raise DocumentProblem(path, f"expected non-empty text, got {value!r}")
    return value.strip()


def flag(value: Any, path: str) -> bool:
    if not isinstance(value, bool):
        raise DocumentProblem(path, f"expected true or false, got {value!r}")
    return value


def numbers(count: int) -> Callable[[Any, str], tuple[float, ...]]:
    def convert(value: Any, path: str) -> tuple[float, ...]:
        if not isinstance(value, list) or len(value) != count:
            raise DocumentProblem(path, f"expected a list of {count} numbers, got {value!r}")
        return tuple(number(v, f"{path}[{i}]") for i, v in enumerate(value))

    return convert


def choice(options: tuple[str, ...]) -> Callable[[Any, str], str]:
    def convert(value: Any, path: str) -> str:
        if value not in options:
            raise DocumentProblem(path, f"expected one of {', '.join(options)}, got {value!r}")
        return value

    return convert


def items(value: Any, path: str) -> list[Any]:
    if not isinstance(value, list):
        raise DocumentProblem(path, f"expected a list, got {kind(value)}")
    return value


def polygon(value: Any, path: str) -> tuple[tuple[float, float], ...]:
    """A polygon as [[x, y], ...] (3+ points) or a rectangle as {min: [x, y], max: [x, y]}."""
    if isinstance(value, dict):
        rect = Section(value, path)
        x0, y0 = rect.get("min", numbers(2))
        x1, y1 = rect.get("max", numbers(2))
        rect.done()
        if x1 <= x0 or y1 <= y0:
            raise DocumentProblem(path, "rectangle max must be greater than min on both axes")
        points: tuple[tuple[float, float], ...] = ((x0, y0), (x1, y0), (x1, y1), (x0, y1))
    elif isinstance(value, list) and len(value) >= 3:
        points = tuple(numbers(2)(p, f"{path}[{i}]") for i, p in enumerate(value))  # type: ignore[misc]
    else:
        raise DocumentProblem(
            path, f"expected a polygon [[x, y], ...] of 3+ points or {{min, max}}, got {value!r}"
        )
    shape = Polygon(points)
    if not shape.is_valid or shape.area <= 0.0:
        raise DocumentProblem(path, "polygon is degenerate or crosses itself")
    return points


def read_document(
    path: Path, what: str, error: type[UserError], *, allow_empty: bool = False
) -> tuple[Any, Lines]:
    """The document at `path` as Python data with the line of every key path.

    Size, nesting and alias expansion are bounded (nava3_bt/limits.py), so a huge or
    malicious file is one line, not a hang or an exhausted memory."""
    try:
        size = path.stat().st_size
        if size > MAX_DOCUMENT_BYTES:
            raise error(
                f"{path}: {what} is {size / 1e6:.1f} MB, over the limit of"
                f" {MAX_DOCUMENT_BYTES / 1e6:.1f} MB"
            )
        content = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise error(f"{path}: cannot read {what} ({exc.strerror or exc})") from None
    except UnicodeDecodeError:
        raise error(f"{path}: {what} is not UTF-8 text") from None
    try:
        loader = CheckedLoader(content)
        try:
            node = loader.get_single_node()
        finally:
            loader.dispose()
    except TooLarge:
        raise error(f"{path}: {what} has more than {MAX_DOCUMENT_NODES:,} YAML nodes") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f":{mark.line + 1}:{mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise error(f"{path}{where}: malformed YAML: {problem}") from None
    if node is None:
        if allow_empty:
            return None, Lines()
        raise error(f"{path}: {what} is empty")
    lines = Lines()
    with located_problems(path, lines, error):
        try:
            return to_python(node, "", lines), lines
        except TooLarge:
            raise error(
                f"{path}: {what} expands to more than {MAX_DOCUMENT_NODES:,} YAML nodes"
                " through its aliases"
            ) from None
        except yaml.YAMLError as exc:  # a scalar that does not construct (a bad !!timestamp)
            problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
            raise error(f"{path}: malformed YAML: {problem}") from None


@contextlib.contextmanager
def located_problems(path: Path, lines: Lines, error: type[UserError]) -> Iterator[None]:
    """Turn a DocumentProblem raised inside into `error("FILE:LINE: key: message")`."""
    try:
        yield
    except DocumentProblem as problem:
        line = lines.line(problem.path)
        where = f":{line}" if line else ""
        key = f" {problem.path}:" if problem.path else ""
        raise error(f"{path}{where}:{key} {problem.message}") from None
