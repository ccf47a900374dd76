"""Load a case from TOML, apply ``--set`` overrides, and turn validation errors into messages.

Every error is a :class:`CaseError` whose text names the key, repeats the bad value and says
what would be accepted; the CLI prints it without a traceback.
"""
from __future__ import annotations

import tomllib
from importlib import resources
from pathlib import Path
from typing import Any, Iterable

import tomli_w
from pydantic import ValidationError

from .schema import Case


class CaseError(ValueError):
    """A case that cannot be run, with a message meant for the user."""


def _format_validation_error(err: ValidationError, source: str) -> str:
    lines = [f"invalid case {source}:"]
    for e in err.errors():
        loc = ".".join(str(p) for p in e["loc"])
        kind = e["type"]
        val = e.get("input")
        msg = e["msg"]
        if msg.startswith("Value error, "):
            msg = msg[len("Value error, "):]
        if kind == "extra_forbidden":
            lines.append(f"  - unknown key '{loc}' (value {val!r}): remove it or check its spelling")
        elif kind == "missing":
            lines.append(f"  - missing required key '{loc}'")
        elif loc:
            lines.append(f"  - {loc} = {val!r}: {msg}")
        else:
            lines.append(f"  - {msg}")
    return "\n".join(lines)


def parse_override(item: str) -> tuple[list[str], Any]:
    """``"time.end=2"`` → (["time", "end"], 2). The value is read as TOML; bare words are strings."""
    if "=" not in item:
        raise CaseError(f"--set {item!r}: expected KEY=VALUE, e.g. --set time.end=2")
    key, raw = item.split("=", 1)
    key, raw = key.strip(), raw.strip()
    if not key:
        raise CaseError(f"--set {item!r}: the key before '=' is empty")
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw
    return key.split("."), value


def apply_overrides(data: dict, overrides: Iterable[str]) -> dict:
    data = _deepcopy(data)
    for item in overrides:
        path, value = parse_override(item)
        node = data
        for p in path[:-1]:
            child = node.setdefault(p, {})
            if not isinstance(child, dict):
                raise CaseError(f"--set {item!r}: '{p}' is a value, not a table")
            node = child
        node[path[-1]] = value
    return data


def _deepcopy(d):
    if isinstance(d, dict):
        return {k: _deepcopy(v) for k, v in d.items()}
    if isinstance(d, list):
        return [_deepcopy(v) for v in d]
    return d


def case_from_dict(data: dict, source: str = "<dict>") -> Case:
    try:
        return Case.model_validate(data)
    except ValidationError as err:
        raise CaseError(_format_validation_error(err, source)) from None


def load_case(path: str | Path | None = None, overrides: Iterable[str] = ()) -> Case:
    """Read a case file (or the built-in default case when ``path`` is None)."""
    if path is None:
        text = resources.files("wavetank").joinpath("default_case.toml").read_text()
        source = "<built-in default>"
    else:
        p = Path(path)
        if not p.is_file():
            raise CaseError(f"case file '{p}' does not exist (check the path)")
        text = p.read_text()
        source = f"'{p}'"
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise CaseError(f"case file {source} is not valid TOML: {err}") from None
    data = apply_overrides(data, overrides)
    return case_from_dict(data, source)


def case_to_toml(case: Case) -> str:
    """The resolved case (defaults filled in) as TOML; ``None`` entries are left out."""
    data = case.model_dump(mode="json", exclude_none=True)
    return tomli_w.dumps(data)
