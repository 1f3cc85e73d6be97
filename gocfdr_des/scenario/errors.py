"""Turn pydantic validation errors into one readable message per problem.

Each line names the YAML path, the rule broken and the value; unknown keys get a
"did you mean" hint drawn from the keys allowed at that place.
"""

from __future__ import annotations

import difflib
import types
import typing
from typing import Any

from pydantic import BaseModel, ValidationError


def _unwrap(annotation: Any) -> list[Any]:
    """Candidate types inside Optional/Union/Annotated."""
    origin = typing.get_origin(annotation)
    if origin is typing.Annotated:
        return _unwrap(typing.get_args(annotation)[0])
    if origin in (typing.Union, types.UnionType):
        out: list[Any] = []
        for arg in typing.get_args(annotation):
            out.extend(_unwrap(arg))
        return out
    return [annotation]


def _child(annotation: Any, part: str | int) -> Any | None:
    for candidate in _unwrap(annotation):
        if isinstance(candidate, type) and issubclass(candidate, BaseModel):
            for name, info in candidate.model_fields.items():
                if part in (name, info.alias):
                    return info.annotation
        origin = typing.get_origin(candidate)
        if origin in (list, tuple) and isinstance(part, int):
            return typing.get_args(candidate)[0]
        if origin is dict and isinstance(part, str):
            return typing.get_args(candidate)[1]
    return None


def allowed_keys(root: type[BaseModel], loc: tuple[str | int, ...]) -> list[str]:
    """Keys (aliases) accepted at ``loc`` in the model tree rooted at ``root``."""
    annotation: Any = root
    for part in loc:
        annotation = _child(annotation, part)
        if annotation is None:
            return []
    for candidate in _unwrap(annotation):
        if isinstance(candidate, type) and issubclass(candidate, BaseModel):
            return [info.alias or name for name, info in candidate.model_fields.items()]
    return []


def dotted(loc: tuple[str | int, ...]) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def format_validation_error(
    error: ValidationError, root: type[BaseModel], *, prefix: str = ""
) -> str:
    lines = []
    for item in error.errors():
        loc = tuple(p for p in item["loc"] if not (isinstance(p, str) and "[" in p))
        path = dotted(loc)
        if prefix:
            path = f"{prefix}.{path}" if path else prefix
        if item["type"] == "extra_forbidden":
            keys = allowed_keys(root, loc[:-1])
            hint = difflib.get_close_matches(str(loc[-1]), keys, n=1)
            tip = f"; did you mean '{hint[0]}'?" if hint else f" (allowed: {', '.join(keys)})"
            lines.append(f"{path}: unknown key{tip}")
            continue
        message = item["msg"].removeprefix("Value error, ")
        value = item.get("input")
        shown = "" if isinstance(value, dict | list) or value is None else f" (got {value!r})"
        if item["type"] == "missing":
            shown = ""
            message = "required key is missing"
        lines.append(f"{path or '<top level>'}: {message}{shown}")
    return "\n".join(lines)
