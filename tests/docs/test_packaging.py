"""Every Python package of the source tree is listed in pyproject.toml, so an installed copy has it.

(An unlisted sub-package imports fine from a checkout but is missing from a wheel: the README's
commands install the wheel.)
"""
from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _listed_packages() -> set[str]:
    text = (ROOT / "pyproject.toml").read_text(encoding="utf-8")
    m = re.search(r"^packages\s*=\s*\[(.*?)\]", text, re.M | re.S)
    assert m, "pyproject.toml has no [tool.setuptools] packages list"
    return set(re.findall(r'"([^"]+)"', m.group(1)))


def test_every_package_directory_is_listed():
    found = {".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "hexa_sym").rglob("__init__.py")}
    missing = sorted(found - _listed_packages())
    assert not missing, f"add to [tool.setuptools] packages in pyproject.toml: {missing}"


def test_every_listed_package_exists():
    listed = _listed_packages() - {"hexa_sym._csrc"}       # mapped onto codegen/ by package-dir
    absent = sorted(p for p in listed if not (ROOT / Path(*p.split(".")) / "__init__.py").is_file())
    assert not absent, f"pyproject.toml lists packages that do not exist: {absent}"
    assert (ROOT / "codegen" / "hexa_batch.c").is_file()
