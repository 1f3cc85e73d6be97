"""MkDocs hook: the CLI and scenario references, generated from their sources at every build,
and the figures of the model cards that ``docs/models.md`` embeds.

``docs/reference/cli.md`` is every subcommand's ``--help`` (from ``gocfdr_des.cli``'s
parsers) and ``docs/reference/scenario.md`` every section of the scenario file with its
fields, types, defaults and descriptions (from the pydantic schema, as ``gocfdr schema``
prints it). Nothing in them is written by hand, so they cannot fall behind the code.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

REFERENCE = Path(__file__).resolve().parent.parent / "reference"
ROOT = REFERENCE.parent.parent
#: files the embedded model cards show, served beside the page that embeds them
CARD_FIGURES = {"finetuned/loss.png": ROOT / "models" / "slm" / "finetuned" / "loss.png"}


def _subparsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


def _walk(name: str, parser: argparse.ArgumentParser) -> list[tuple[str, argparse.ArgumentParser]]:
    found = [(name, parser)]
    for sub, child in _subparsers(parser).items():
        found += _walk(f"{name} {sub}", child)
    return found


def commands() -> list[tuple[str, argparse.ArgumentParser]]:
    """Every command line of ``gocfdr``, the top level first, with its parser."""
    from gocfdr_des.cli import build_parser

    return _walk("gocfdr", build_parser())


def cli_reference() -> str:
    """The CLI page: one section per command, its help text as argparse prints it."""
    lines = [
        "# CLI reference",
        "",
        "Generated from the parsers of `gocfdr_des.cli` at every build of these pages.",
        "Exit status everywhere: 0 ok, 2 bad input (one line naming the argument or file and",
        "the rule), 1 internal error; `gocfdr diff` exits 1 when a result differs.",
        "",
    ]
    for name, parser in commands():
        parser.prog = name
        lines += [f"## `{name}`", "", "```text", parser.format_help().rstrip(), "```", ""]
    return "\n".join(lines)


def _type(field: dict[str, Any]) -> str:
    if "$ref" in field:
        return field["$ref"].rsplit("/", 1)[-1]
    if "anyOf" in field:
        return " or ".join(_type(option) for option in field["anyOf"])
    if field.get("type") == "array":
        return f"list of {_type(field.get('items', {}))}"
    return str(field.get("type", "any"))


def _cell(text: Any) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _fields_table(schema: dict[str, Any], definition: dict[str, Any]) -> list[str]:
    """A table of ``definition``'s fields; a field without a description of its own takes
    that of the type it refers to, and a nested default is named by its type."""
    rows = ["| field | type | default | description |", "|---|---|---|---|"]
    required = set(definition.get("required", []))
    for key, field in definition.get("properties", {}).items():
        if key in required:
            default = "required"
        elif isinstance(field.get("default"), dict):
            default = f"the defaults of `{_type(field)}`"
        elif "default" in field:
            default = f"`{json.dumps(field['default'])}`"
        else:
            default = "computed"
        nested = _definition(schema, field) or {}
        text = field.get("description") or nested.get("description", "")
        rows.append(f"| `{key}` | {_cell(_type(field))} | {_cell(default)} | {_cell(text)} |")
    return rows


def _definition(schema: dict[str, Any], field: dict[str, Any]) -> dict[str, Any] | None:
    refs = [field, *field.get("anyOf", [])]
    for ref in refs:
        if "$ref" in ref:
            return schema["$defs"][ref["$ref"].rsplit("/", 1)[-1]]
    return None


def section_names() -> list[str]:
    """The top-level sections of a scenario file."""
    from gocfdr_des.scenario.schema import ScenarioSpec

    return list(ScenarioSpec.model_json_schema(by_alias=True)["properties"])


def scenario_reference() -> str:
    """The scenario page: each top-level section, its description and its fields; then
    every nested type the sections use."""
    from gocfdr_des.scenario.schema import ScenarioSpec

    schema = ScenarioSpec.model_json_schema(by_alias=True)
    lines = [
        "# Scenario reference",
        "",
        "Generated from the scenario schema (`gocfdr schema`) at every build of these pages.",
        'Quantities with units are strings such as `"24 MHz"` or `"50 m"`.',
        "",
        "## Top-level sections",
        "",
        *_fields_table(schema, schema),
        "",
    ]
    for name, definition in schema["$defs"].items():
        lines += [f"## `{name}`", "", _cell(definition.get("description", "")), ""]
        if definition.get("properties"):
            lines += [*_fields_table(schema, definition), ""]
        elif "enum" in definition:
            lines += ["One of: " + ", ".join(f"`{v}`" for v in definition["enum"]), ""]
    return "\n".join(lines)


def write_references() -> list[Path]:
    """Write both pages into ``docs/reference/``."""
    REFERENCE.mkdir(parents=True, exist_ok=True)
    pages = {"cli.md": cli_reference(), "scenario.md": scenario_reference()}
    written = []
    for name, text in pages.items():
        path = REFERENCE / name
        if not path.is_file() or path.read_text() != text:
            path.write_text(text)
        written.append(path)
    return written


def on_pre_build(config: Any) -> None:
    """MkDocs entry point: the generated pages."""
    write_references()


def on_files(files: Any, config: Any) -> Any:
    """MkDocs entry point: the model cards' figures, from ``models/``."""
    from mkdocs.structure.files import File

    for name, source in CARD_FIGURES.items():
        files.append(File.generated(config, name, abs_src_path=str(source)))
    return files
