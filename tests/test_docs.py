"""The documentation: the case reference is generated from the schema and current, every key
has a description, and the README keeps the two set-up commands CI runs."""
from __future__ import annotations

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _gen():
    spec = importlib.util.spec_from_file_location("gen_case_reference",
                                                  ROOT / "docs" / "gen_case_reference.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_case_reference_is_current():
    gen = _gen()
    assert gen.main(["--check"]) == 0, "run: python docs/gen_case_reference.py"


def test_every_case_key_has_a_description():
    gen = _gen()
    assert gen.undocumented() == []


def test_case_reference_lists_every_key_once():
    gen = _gen()
    page = (ROOT / "docs" / "user-guide" / "case-file.md").read_text(encoding="utf-8")
    keys = [k for name, model in gen.tables() for k, *_ in gen.rows(model, f"{name}.")]
    assert len(keys) == len(set(keys)) > 80
    for k in keys:
        assert page.count(f"| `{k}` |") == 1, k


def test_readme_is_short_and_keeps_the_set_up_commands():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    assert len(text.splitlines()) <= 150
    assert 'pip install -c constraints.txt ".[test]" && wavetank run' in text
    assert "python -m pytest" in text


def test_every_nav_page_exists():
    import re
    nav = (ROOT / "mkdocs.yml").read_text(encoding="utf-8")
    pages = re.findall(r"^\s*-\s*(?:[^:#\n]+:\s*)?([\w\-/]+\.md)\s*$", nav, flags=re.M)
    assert len(pages) > 20
    missing = [p for p in pages if not (ROOT / "docs" / p).is_file()]
    assert missing == []


def test_validation_tables_are_current():
    spec = importlib.util.spec_from_file_location("gen_validation",
                                                  ROOT / "docs" / "gen_validation.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    assert mod.main(["--check"]) == 0, "run: python docs/gen_validation.py"
