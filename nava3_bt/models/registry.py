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
from pathlib import Path
from typing import Any

import yaml

from nava3_bt.errors import UserError
from nava3_bt.models.interfaces import PointingModel, ReasoningModel
from nava3_bt.models.prompts import Prompts

REASONERS = ("offline", "openai", "transformers")
POINTERS = ("sim", "openai", "transformers")
SECTIONS = ("reasoner", "pointer", "prompts")


def load_models_file(path: Path | None) -> dict[str, Any]:
    if path is None:
        return {}
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
    except OSError as exc:
        raise UserError(f"{path}: cannot read models file ({exc.strerror or exc})") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f":{mark.line + 1}" if mark else ""
        raise UserError(f"{path}{where}: malformed YAML in models file") from None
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
    return data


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
    return options


def _endpoint(section: dict[str, Any], where: str):
    from nava3_bt.models.openai_backend import OpenAIEndpoint

    return OpenAIEndpoint(**_options(section, OpenAIEndpoint, where))


def _local_model(section: dict[str, Any], where: str):
    from nava3_bt.models.transformers_backend import LocalCheckpoint, QwenVL

    options = _options(section, LocalCheckpoint, where)
    return QwenVL(LocalCheckpoint(**{**options, "path": Path(options["path"]).expanduser()}))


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
    if backend == "offline":
        from nava3_bt.models.offline_reasoner import OfflineReasoner

        return OfflineReasoner(embedder=embedder_factory())
    if backend == "openai":
        from nava3_bt.models.openai_backend import OpenAIChat, OpenAIReasoner

        return OpenAIReasoner(
            OpenAIChat(_endpoint(section, "reasoner")), Prompts.from_config(config.get("prompts"))
        )
    if backend == "transformers":
        from nava3_bt.models.transformers_backend import TransformersReasoner

        return TransformersReasoner(
            _local_model(section, "reasoner"), Prompts.from_config(config.get("prompts"))
        )
    raise UserError(f"unknown reasoner {backend!r}: use one of {', '.join(REASONERS)}")


def build_pointer(name: str | None, config: dict[str, Any], sim_pointer_factory) -> PointingModel:
    section = dict(config.get("pointer") or {})
    backend = name or section.get("backend", "sim")
    if backend == "sim":
        return sim_pointer_factory()
    if backend == "openai":
        from nava3_bt.models.openai_backend import OpenAIChat, OpenAIPointer

        return OpenAIPointer(
            OpenAIChat(_endpoint(section, "pointer")), Prompts.from_config(config.get("prompts"))
        )
    if backend == "transformers":
        from nava3_bt.models.transformers_backend import TransformersPointer

        return TransformersPointer(
            _local_model(section, "pointer"), Prompts.from_config(config.get("prompts"))
        )
    raise UserError(f"unknown pointer {backend!r}: use one of {', '.join(POINTERS)}")
