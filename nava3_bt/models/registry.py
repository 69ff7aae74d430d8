"""Model backends by name, configured from a YAML file and the command line.

    reasoner: {backend: openai, base_url: ..., model: gpt-4o, api_key_env: OPENAI_API_KEY}
    pointer:  {backend: openai, base_url: ..., model: robopoint, convention: normalized}
    prompts:  {point: "Locate several points on the {query}. ..."}

Reasoners: offline (default), openai, transformers. Pointers: sim (default, simulated perception, sim
only), openai, transformers (a local Qwen2.5-VL checkpoint directory: `path`, `dtype`,
`device`, `min_pixels`, `max_pixels`, `max_new_tokens`). Everything is checked before the
robot moves.
"""

from __future__ import annotations

import dataclasses
import importlib
from collections.abc import Callable
from pathlib import Path
from typing import Any

from nava3_bt.errors import UserError
from nava3_bt.limits import (
    MODEL_MAX_TOKENS,
    MODEL_RETRIES,
    MODEL_TEMPERATURE,
    MODEL_TIMEOUT_S,
    within,
)
from nava3_bt.models.interfaces import PointingModel, ReasoningModel
from nava3_bt.models.point_parsing import Convention
from nava3_bt.models.prompts import Prompts
from nava3_bt.yaml_document import read_document

# Backend name -> (module, class), python-can's BACKENDS: modules import when used, so a
# backend's heavy or optional dependencies only matter to those who pick it. Each class
# builds itself from its checked options (`from_config`).
REASONER_BACKENDS: dict[str, tuple[str, str]] = {
    "offline": ("nava3_bt.models.offline_reasoner", "OfflineReasoner"),
    "openai": ("nava3_bt.models.openai_backend", "OpenAIReasoner"),
    "transformers": ("nava3_bt.models.transformers_backend", "TransformersReasoner"),
}
SIM_POINTER = "sim"  # built by the simulator's front-end: it reads the world's truth
POINTER_BACKENDS: dict[str, tuple[str, str]] = {
    "openai": ("nava3_bt.models.openai_backend", "OpenAIPointer"),
    "transformers": ("nava3_bt.models.transformers_backend", "TransformersPointer"),
}
REASONERS = tuple(REASONER_BACKENDS)
POINTERS = (SIM_POINTER, *POINTER_BACKENDS)
SECTIONS = ("reasoner", "pointer", "prompts")


def load_models_file(path: Path | None) -> dict[str, Any]:
    """The models file, read with the document limits; its prompts are checked here, so a bad
    template fails at start-up even when the backends that use it are not picked."""
    if path is None:
        return {}
    data, _ = read_document(path, "models file", UserError, allow_empty=True)
    data = data or {}
    if (
        not isinstance(data, dict)
        or set(data) - set(SECTIONS)
        or not all(isinstance(v, dict) for v in data.values())
    ):
        raise UserError(
            f"{path}: a models file has the sections {', '.join(SECTIONS)}, each a mapping"
        )
    fallback = data.get("reasoner", {}).get("fallback")
    if fallback is not None and not (
        isinstance(fallback, str)
        or (isinstance(fallback, list) and all(isinstance(n, str) for n in fallback))
    ):
        raise UserError(f"{path}: reasoner.fallback is a backend name or a list of them")
    try:
        Prompts.from_config(data.get("prompts"))
        _check_sections(data)
    except UserError as error:
        raise UserError(f"{path}: {error}") from None
    return data


def _check_sections(data: dict[str, Any]) -> None:
    """Each section's options against its backend, before anything loads (a model, an
    embedder): a mistake in the file is found in milliseconds, not after a model load."""
    for role, table in (("reasoner", REASONER_BACKENDS), ("pointer", POINTER_BACKENDS)):
        section = data.get(role) or {}
        backend = section.get("backend", "offline" if role == "reasoner" else SIM_POINTER)
        if backend in table:
            module, name = table[backend]
            cls = getattr(importlib.import_module(module), name)
            if cls.OPTIONS:
                _options(section, cls.OPTIONS, cls.section)


# Ranges of the numeric options any backend declares (nava3_bt/limits.py), by option name.
OPTION_RANGES: dict[str, tuple[float, float]] = {
    "timeout": MODEL_TIMEOUT_S,
    "max_retries": MODEL_RETRIES,
    "max_tokens": MODEL_MAX_TOKENS,
    "max_new_tokens": MODEL_MAX_TOKENS,
    "temperature": MODEL_TEMPERATURE,
    "min_pixels": (1, 1e9),
    "max_pixels": (1, 1e9),
}
CONVENTIONS = tuple(c.value for c in Convention)


def _options(section: dict[str, Any], cls: type, where: str) -> dict[str, Any]:
    """A section's options for the dataclass `cls`, checked: names known, types as declared."""
    fields = {f.name: f for f in dataclasses.fields(cls)}
    options = {k: v for k, v in section.items() if k not in ("backend", "fallback")}
    unknown = sorted(set(options) - set(fields))
    if unknown:
        raise UserError(
            f"{where}: unknown option(s) {', '.join(unknown)}; known: {', '.join(sorted(fields))}"
        )
    missing = sorted(
        n for n, f in fields.items() if f.default is dataclasses.MISSING and n not in options
    )
    if missing:
        raise UserError(f"{where}: missing option(s) {', '.join(missing)}")
    for name, value in options.items():
        default = fields[name].default
        expected = type(default) if default is not dataclasses.MISSING else str
        ok = (
            isinstance(value, int | float) and not isinstance(value, bool)
            if expected in (int, float)
            else (isinstance(value, expected))
        )
        if not ok:
            raise UserError(f"{where}.{name}: expected {expected.__name__}, got {value!r}")
        if expected is int and isinstance(value, float) and not value.is_integer():
            raise UserError(f"{where}.{name}: expected a whole number, got {value!r}")
        if name in OPTION_RANGES:
            within(f"{where}.{name}", value, *OPTION_RANGES[name])
        if name == "convention" and value not in CONVENTIONS:
            raise UserError(
                f"{where}.convention: expected one of {', '.join(CONVENTIONS)}, got {value!r}"
            )
    return options


def _backend(
    table: dict[str, tuple[str, str]],
    backend: str,
    section: dict[str, Any],
    config: dict[str, Any],
    embedder_factory: Callable[[], Any],
):
    module, name = table[backend]
    cls = getattr(importlib.import_module(module), name)
    options = _options(section, cls.OPTIONS, cls.section) if cls.OPTIONS else {}
    return cls.from_config(
        options,
        prompts=Prompts.from_config(config.get("prompts")),
        embedder_factory=embedder_factory,
    )


def build_reasoner(name: str | None, config: dict[str, Any], embedder_factory) -> ReasoningModel:
    """The configured reasoner; `fallback: offline` (or a list) in its section chains others after it."""
    section = dict(config.get("reasoner") or {})
    fallback = section.pop("fallback", None)
    primary = _reasoner(
        name or section.get("backend", "offline"), section, config, embedder_factory
    )
    if not fallback:
        return primary
    from nava3_bt.models.fallback import FallbackReasoner

    names = [fallback] if isinstance(fallback, str) else list(fallback)
    if any(n != "offline" for n in names):
        raise UserError(
            f"reasoner.fallback: only 'offline' can follow another reasoner, got {names}"
        )
    return FallbackReasoner([primary, *(_reasoner(n, {}, config, embedder_factory) for n in names)])


def _reasoner(
    backend: str, section: dict[str, Any], config: dict[str, Any], embedder_factory
) -> ReasoningModel:
    if backend not in REASONER_BACKENDS:
        raise UserError(f"unknown reasoner {backend!r}: use one of {', '.join(REASONERS)}")
    return _backend(REASONER_BACKENDS, backend, section, config, embedder_factory)


def pointer_backend(name: str | None, config: dict[str, Any]) -> str:
    """The pointer backend a run will build: `name` if given, else the models file's."""
    return name or dict(config.get("pointer") or {}).get("backend", SIM_POINTER)


def build_pointer(name: str | None, config: dict[str, Any], sim_pointer_factory) -> PointingModel:
    section = dict(config.get("pointer") or {})
    backend = pointer_backend(name, config)
    if backend == SIM_POINTER:
        return sim_pointer_factory()
    if backend not in POINTER_BACKENDS:
        raise UserError(f"unknown pointer {backend!r}: use one of {', '.join(POINTERS)}")
    return _backend(POINTER_BACKENDS, backend, section, config, lambda: None)
