"""The documentation says what the code does: docs/*.md against the code, links, the site.

- docs/scenario.md has one table per table of the scenario schema
  (:data:`vffnull.scenario.schema.ROOT`) and of a sweep file, with exactly the keys the code
  accepts, "required" exactly where the code requires a key, the defaults the validator fills
  in, and the valid values of every key that takes a choice (found by giving each key a bad
  string and reading the validator's "expected one of ..." message);
- docs/summary.md lists every key of a real summary.json (nested keys as dotted paths, link and
  file names as ``<link>``, ``<file>``), says "never" null only of keys that are not, and lists
  every series of timeseries.npz with its number of axes and every figure file;
- docs/api.md lists exactly the names of ``vffnull.__all__``;
- the examples of docs/scenario.md load;
- every relative link of README.md and docs/*.md reaches a file, and its anchor a heading;
- ``mkdocs build --strict`` builds the site with no warning.
"""

from __future__ import annotations

import copy
import json
import re
import subprocess
import sys
import tomllib
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import pytest

import vffnull
from vffnull.app.sweep import spec as sweep_spec
from vffnull.errors import VffnullError
from vffnull.scenario import schema

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
PAGES = sorted(DOCS.glob("*.md"))

_FENCE = re.compile(r"^```.*?^```[ \t]*$", re.S | re.M)
_CELL_SPLIT = re.compile(r"(?<!\\)\|")
_CODE = re.compile(r"`([^`]+)`")


class MdTable(NamedTuple):
    """A markdown table: the heading above it, its header cells and its rows of cells."""

    heading: str
    header: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]


def _without_code_blocks(text: str) -> str:
    return _FENCE.sub("", text)


def _tables(path: Path) -> list[MdTable]:
    """The tables of a markdown file, outside code blocks."""
    tables: list[MdTable] = []
    heading = ""
    rows: list[tuple[str, ...]] = []

    def close() -> None:
        if rows:
            body = tuple(r for r in rows[1:] if not all(set(c) <= set("-: ") for c in r))
            tables.append(MdTable(heading, rows[0], body))
        rows.clear()

    for line in _without_code_blocks(path.read_text(encoding="utf-8")).splitlines():
        if line.startswith("|"):
            cells = _CELL_SPLIT.split(line.strip().removeprefix("|").removesuffix("|"))
            rows.append(tuple(c.strip() for c in cells))
            continue
        close()
        if line.startswith("#"):
            heading = line.lstrip("#").strip().replace("`", "")
    close()
    return tables


def _key(cell: str, where: str) -> str:
    """The key of a first cell, which must be one code span."""
    match = re.fullmatch(r"`([^`]+)`", cell)
    assert match, f"{where}: the first cell {cell!r} is not one `key`"
    return match.group(1)


def _keyed(path: Path, header: tuple[str, ...]) -> list[MdTable]:
    return [t for t in _tables(path) if t.header[: len(header)] == header]


# --- docs/scenario.md against the schema ------------------------------------------------------

SCENARIO = DOCS / "scenario.md"
_KEY_HEADER = ("key", "type", "unit", "default", "what it does")


def _schema_sections() -> dict[str, tuple[set[str], set[str]]]:
    """Each documented heading -> (the keys the code accepts there, the required ones)."""
    values = {k for k, node in schema.ROOT.keys.items() if isinstance(node, schema.Value)}
    out = {"Top level": (values, values & schema.ROOT.required)}
    for key, node in schema.ROOT.keys.items():
        if isinstance(node, schema.Table):
            out[f"[{key}]"] = (set(node.keys), set(node.required))
        elif isinstance(node, schema.Tables):
            out[f"[[{key}]]"] = (set(node.item.keys), set(node.item.required))
    out["Sweep file: top level"] = (set(sweep_spec._TOP_KEYS), {"scenario"})
    out["Sweep file: [random]"] = (set(sweep_spec._RANDOM_KEYS), {"samples"})
    return out


def _scenario_rows() -> dict[str, dict[str, tuple[str, ...]]]:
    """Each heading of docs/scenario.md -> its key -> its row."""
    out: dict[str, dict[str, tuple[str, ...]]] = {}
    for table in _keyed(SCENARIO, _KEY_HEADER):
        rows = out.setdefault(table.heading, {})
        for row in table.rows:
            key = _key(row[0], f"docs/scenario.md, {table.heading}")
            assert key not in rows, f"{table.heading}: {key} documented twice"
            rows[key] = row
    return out


def test_scenario_page_has_exactly_the_keys_the_schema_accepts() -> None:
    documented = _scenario_rows()
    expected = _schema_sections()
    assert set(documented) == set(expected), set(documented) ^ set(expected)
    for heading, (keys, required) in expected.items():
        rows = documented[heading]
        assert set(rows) == keys, f"{heading}: {set(rows) ^ keys}"
        for key, row in rows.items():
            says_required = row[3] == "required"
            assert says_required == (key in required), f"{heading} {key}: default {row[3]!r}"
            assert row[4], f"{heading} {key}: no description"
            assert row[2] == "" or "[" in row[2], f"{heading} {key}: unit {row[2]!r} not in []"


def _minimal() -> dict[str, Any]:
    """A valid scenario with only the required keys, an obstacle and an external force."""
    return {
        "name": "minimal",
        "duration": 0.1,
        "robot": {
            "urdf": str(ROOT / "robots" / "planar_4dof.urdf"),
            "tip": "ee",
            "task": "xy",
            "q0": [0.785, 0.0, -1.571, 0.0],
        },
        "reference": {"position": [3.2, 1.8]},
        "controller": {"Ks": 8.0, "Kp": 30.0, "K_theta": 10.0, "Kv": 2.0},
        "field": {"gamma": 0.05, "eta0": 0.8, "eta_min": 0.02},
        "obstacles": [{"name": "disk", "shape": "sphere", "radius": 0.2, "position": [1.8, 2, 0]}],
        "external_force": {"force": [0.0, 0.0, 0.0]},
    }


def _literal(cell: str) -> tuple[bool, Any]:
    """(True, value) if the cell is one code span holding a TOML value."""
    match = re.fullmatch(r"`([^`]+)`", cell)
    if not match:
        return False, None
    try:
        return True, tomllib.loads(f"v = {match.group(1)}")["v"]
    except tomllib.TOMLDecodeError:
        return False, None  # a key's name, such as `q0`


def _raw_table(raw: dict[str, Any], heading: str) -> dict[str, Any] | None:
    if heading == "Top level":
        return raw
    name = heading.strip("[]")
    table = raw.get(name)
    return table[0] if isinstance(table, list) else table


def test_scenario_page_defaults_are_the_validators() -> None:
    raw = vffnull.scenario_from_dict(_minimal(), base_dir=ROOT).raw
    checked = 0
    for heading, rows in _scenario_rows().items():
        table = _raw_table(raw, heading)
        if table is None:
            continue  # the sweep file's tables
        for key, row in rows.items():
            is_literal, value = _literal(row[3])
            if is_literal and key in table:
                assert table[key] == value, (
                    f"{heading} {key}: documented {value!r}, is {table[key]!r}"
                )
                checked += 1
    assert checked >= 15, checked


def _choices(data: dict[str, Any], path: tuple[str | int, ...]) -> list[str] | None:
    """The valid values the validator names when the key at ``path`` is a bad string."""
    bad = copy.deepcopy(data)
    node: Any = bad
    for part in path[:-1]:
        node = node.setdefault(part, {}) if isinstance(part, str) else node[part]
    node[path[-1]] = "not-a-valid-value"
    dotted = ".".join(str(p) for p in path if isinstance(p, str))
    shown = re.sub(r"^obstacles\.", "obstacles[0].", dotted)
    try:
        vffnull.scenario_from_dict(bad, base_dir=ROOT)
    except VffnullError as exc:
        match = re.search(rf": {re.escape(shown)}: expected one of (.*?), found", str(exc))
        return re.findall(r"'([^']*)'", match.group(1)) if match else None
    return None  # any string (a name, a frame) is valid there


def test_scenario_page_lists_the_valid_values_of_every_choice() -> None:
    data = _minimal()
    found = {}
    for heading, rows in _scenario_rows().items():
        if heading.startswith("Sweep"):
            continue
        prefix: tuple[str | int, ...] = ()
        if heading == "[[obstacles]]":
            prefix = ("obstacles", 0)
        elif heading != "Top level":
            prefix = (heading.strip("[]"),)
        for key, row in rows.items():
            choices = _choices(data, (*prefix, key))
            if choices is not None:
                found[f"{heading} {key}"] = choices
                for choice in choices:
                    assert f'`"{choice}"`' in row[1], (
                        f"{heading} {key}: {choice!r} not in {row[1]!r}"
                    )
    assert {"[sim] plant", "[field] meshes", "[controller] law", "[[obstacles]] shape"} <= set(
        found
    ), found


def _blocks(path: Path, language: str) -> list[str]:
    return re.findall(rf"^```{language}\n(.*?)^```", path.read_text(encoding="utf-8"), re.S | re.M)


def test_scenario_page_examples_load(tmp_path: Path) -> None:
    scenario, sweep = _blocks(SCENARIO, "toml")
    loaded = vffnull.scenario_from_dict(tomllib.loads(scenario), base_dir=tmp_path)
    assert loaded.name == "panda_circle" and len(loaded.obstacles) == 1
    file = tmp_path / "sweep.toml"
    file.write_text(sweep, encoding="utf-8")
    spec = sweep_spec.load_sweep(file)
    assert spec.n_runs == 27 and spec.scenario_path.name == "paper_case1.toml"
    # what the page calls required is refused when missing
    for line in ('scenario = "paper_case1.toml"', "samples = 3"):
        file.write_text(sweep.replace(line, ""), encoding="utf-8")
        with pytest.raises(sweep_spec.SweepError, match="missing"):
            sweep_spec.load_sweep(file)


# --- docs/summary.md against a real run -------------------------------------------------------

SUMMARY = DOCS / "summary.md"
#: summary keys whose sub-keys are names of the run (links, files), shown as a placeholder
_NAMED = {
    "min_clearance_per_link_m": "<link>",
    "field_null_space_share_per_link": "<link>",
    "manifest": "<file>",
}


@pytest.fixture(scope="module")
def real_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The output folder of 0.2 s of paper case 1, with its figures."""
    out = tmp_path_factory.mktemp("docs") / "out"
    scenario = vffnull.load_scenario("paper_case1").with_duration(0.2)
    vffnull.run_scenario(scenario, out, plots=True, replay=False)
    return out


def _paths(value: Any, prefix: str = "") -> dict[str, list[Any]]:
    """Dotted paths of a summary -> the values found there."""
    out: dict[str, list[Any]] = {}
    if not isinstance(value, dict):
        return {prefix: [value]}
    out[prefix] = [value] if prefix else []
    for key, item in value.items():
        part = _NAMED.get(prefix, key)
        for path, found in _paths(item, f"{prefix}.{part}" if prefix else part).items():
            out.setdefault(path, []).extend(found)
    return {k: v for k, v in out.items() if k}


def test_summary_page_has_every_key_of_a_real_summary(real_run: Path) -> None:
    summary = json.loads((real_run / "summary.json").read_text(encoding="utf-8"))
    paths = _paths(summary)
    rows = {}
    for table in _keyed(SUMMARY, ("key", "unit", "meaning", "null when")):
        for row in table.rows:
            rows[_key(row[0], f"docs/summary.md, {table.heading}")] = row
    assert set(rows) == set(paths), set(rows) ^ set(paths)
    for path, row in rows.items():
        if row[3].startswith("never"):
            assert all(v is not None for v in paths[path]), f"{path} is null but says never"
        assert row[1] == "" or "[" in row[1], f"{path}: unit {row[1]!r} not in []"


def test_summary_page_has_every_series_and_figure(real_run: Path) -> None:
    series = np.load(real_run / "timeseries.npz")
    rows = {}
    for table in _keyed(SUMMARY, ("series", "shape", "unit", "meaning")):
        for row in table.rows:
            rows[_key(row[0], "docs/summary.md, timeseries.npz")] = row
    assert set(rows) == set(series.files), set(rows) ^ set(series.files)
    for name, row in rows.items():
        axes = row[1].strip("()").rstrip(",").split(",")
        assert len(axes) == series[name].ndim, f"{name}: {row[1]} but {series[name].shape}"
    figures = {
        re.sub(r"task_\w+\.png$", "task_<axis>.png", f"figures/{p.name}")
        for p in (real_run / "figures").iterdir()
    }
    documented = {
        _key(row[0], "docs/summary.md, figures")
        for table in _keyed(SUMMARY, ("file", "what it shows"))
        for row in table.rows
    }
    assert documented == figures, documented ^ figures


# --- docs/api.md against vffnull.__all__ ------------------------------------------------------


def test_api_page_lists_exactly_the_exported_names() -> None:
    api = DOCS / "api.md"
    documented = [
        _key(row[0], f"docs/api.md, {table.heading}")
        for table in _tables(api)
        if table.header[0] == "name"
        for row in table.rows
    ]
    assert len(documented) == len(set(documented)), "a name documented twice"
    assert set(documented) == set(vffnull.__all__), set(documented) ^ set(vffnull.__all__)


# --- links and the site -----------------------------------------------------------------------

_LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")


def _slug(heading: str) -> str:
    """GitHub's anchor of a heading (mkdocs' toc gives the same for these pages)."""
    text = re.sub(r"[^\w\- ]", "", heading.replace("`", "").strip().lower())
    return text.replace(" ", "-")


def _anchors(path: Path) -> set[str]:
    seen: dict[str, int] = {}
    out = set()
    for line in _without_code_blocks(path.read_text(encoding="utf-8")).splitlines():
        match = re.match(r"#{1,6} (.+)", line)
        if match:
            slug = _slug(match.group(1))
            n = seen.get(slug, 0)
            out.add(slug if n == 0 else f"{slug}-{n}")
            seen[slug] = n + 1
    return out


@pytest.mark.parametrize("page", [ROOT / "README.md", *PAGES], ids=lambda p: p.name)
def test_relative_links_reach_a_file_and_a_heading(page: Path) -> None:
    text = _CODE.sub("", _without_code_blocks(page.read_text(encoding="utf-8")))
    for link in _LINK.findall(text):
        if re.match(r"[a-z]+:", link):
            continue  # https:, mailto:
        target, _, anchor = link.partition("#")
        file = (page.parent / target).resolve() if target else page
        assert file.exists(), f"{page.name}: link {link!r}: no file {file}"
        if anchor:
            assert anchor in _anchors(file), f"{page.name}: link {link!r}: no heading there"


def test_readme_links_every_docs_page() -> None:
    links = set(_LINK.findall((ROOT / "README.md").read_text(encoding="utf-8")))
    missing = [p.name for p in PAGES if p.name != "index.md" and f"docs/{p.name}" not in links]
    assert not missing, missing


def test_site_builds_without_warnings(tmp_path: Path) -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(tmp_path / "site")],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    assert "WARNING" not in proc.stderr, proc.stderr
    pages = {
        p.relative_to(tmp_path / "site").as_posix() for p in (tmp_path / "site").rglob("*.html")
    }
    assert {"index.html", "scenario/index.html", "summary/index.html", "api/index.html"} <= pages
