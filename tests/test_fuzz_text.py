"""Fuzz: hostile text in names, descriptions and paths: in ``replay.html`` (seen in Chromium)
and on the terminal.

A scenario description or an obstacle name holding ``<!--<script>`` must stay data: the page
still renders (status ``ready``) and no injected script runs. Text printed on the terminal
carries no raw control character.
"""

from __future__ import annotations

import json
import logging
import re
from pathlib import Path

import pytest
from browser import dump_dom, require_chromium
from fuzz import assert_no_traceback, assert_user_error, check_outputs, run, write_case1

from vffnull.app.terminal import OneLineFormatter, printable
from vffnull.viz.replay import script_safe_js, script_safe_json

PAYLOAD = (
    "<!--<script>document.body.setAttribute('data-pwned','1')</script>"
    "<SCRIPT>document.body.setAttribute('data-pwned','2')</SCRIPT></script ><!--"
)
HOSTILE = [
    ("comment-script", "d<!--<script>"),
    ("script-close", "</ScRiPt><img src=x onerror=\"document.body.dataset.pwned='3'\">"),
    ("cdata", "]]></script><script>document.body.setAttribute('data-pwned','4')</script>"),
]


def _script_blocks(page: str) -> list[str]:
    """The contents of the page's script elements, split where a browser would end them."""
    return re.findall(r"<script[^>]*>(.*?)</script", page, flags=re.S | re.I)


@pytest.fixture(scope="module")
def hostile_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A short run whose description and obstacle name hold the payloads."""
    folder = tmp_path_factory.mktemp("hostile")
    description = json.dumps(PAYLOAD + "".join(text for _, text in HOSTILE))
    proc = run(
        "run", str(write_case1(folder)), "--out", "out", "--duration", "0.5", "--quiet",
        "--no-plots", "--set", f"description={description}",
        "--set", f"obstacles.0.name={json.dumps(HOSTILE[0][1])}", cwd=folder,
    )  # fmt: skip
    assert_no_traceback(proc)
    assert proc.returncode == 0, proc.stderr
    assert check_outputs(folder / "out") is not None
    return folder / "out" / "replay.html"


def test_replay_blocks_hold_no_html_that_ends_or_comments_them(hostile_run: Path) -> None:
    page = hostile_run.read_text(encoding="utf-8")
    blocks = _script_blocks(page)
    assert len(blocks) == 4, "a script element was cut short or added"
    for block in blocks:
        for bad in ("<!--", "<script", "</script"):
            assert bad not in block.lower()
    info = json.loads(blocks[0])
    assert PAYLOAD in info["title"] and HOSTILE[0][1] in json.dumps(info)
    assert page.rstrip().endswith("</html>")


def test_replay_with_hostile_text_renders_and_runs_no_injected_script(hostile_run: Path) -> None:
    require_chromium()
    dom = dump_dom(hostile_run.as_uri() + "#t=0.2", budget_ms=4000)
    status = re.search(r'data-vff-status="([^"]*)"', dom)
    assert status is not None and status.group(1) == "ready", dom[-2000:]
    body = re.search(r"<body[^>]*>", dom)
    assert body is not None and "data-pwned" not in body.group(0), "an injected script ran"
    assert "<img" not in dom, "injected markup became an element"
    assert 'id="meshcat-pane"' in dom


@pytest.mark.parametrize(("name", "text"), HOSTILE, ids=[c[0] for c in HOSTILE])
def test_script_safe_json_round_trips(name: str, text: str) -> None:
    encoded = script_safe_json({"t": text, "n": [1.5, None]})
    assert not re.search(r"<!--|<script|</script", encoded, re.I)
    assert json.loads(encoded) == {"t": text, "n": [1.5, None]}


def test_script_safe_js_keeps_strings_and_regexes() -> None:
    js = 'var a = "</SCRIPT><!--"; var r = /<!--x/; var b = "</script>";'
    safe = script_safe_js(js)
    assert not re.search(r"<!--|</script", safe, re.I)
    assert safe == 'var a = "<\\/SCRIPT>\\x3C!--"; var r = /\\x3C!--x/; var b = "<\\/script>";'


# ---- the terminal -------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "shown"),
    [
        ("plain name", "plain name"),
        ("a\x1b]0;pwned\x07b", "a\\x1b]0;pwned\\x07b"),
        ("line\nforged: ok", "line\\x0aforged: ok"),
        ("evil\u202egnp.exe", "evil\\u202egnp.exe"),
        ("bytes\udcff", "bytes\\udcff"),
    ],
)
def test_printable_escapes_control_characters(text: str, shown: str) -> None:
    assert printable(text) == shown


def test_warnings_are_one_printable_line() -> None:
    record = logging.LogRecord(
        "vffnull.field", logging.WARNING, __file__, 1, "link %s hit %s", ("l\x1b[2J", "a\nb"), None
    )
    assert OneLineFormatter().format(record) == "vffnull: warning: link l\\x1b[2J hit a\\x0ab"
    # another package's record names its logger (its words are not vffnull's)
    other = logging.LogRecord("numba.core", logging.ERROR, __file__, 1, "slow", (), None)
    assert OneLineFormatter().format(other) == "vffnull: error: numba.core: slow"


def test_scenario_path_with_escapes_is_printed_escaped(tmp_path: Path) -> None:
    proc = run("run", "missing\x1b[2J\x1b]0;x\x07.toml", cwd=tmp_path, timeout=60)
    line = assert_user_error(proc, "\\x1b[2J")
    assert "\x1b" not in proc.stderr and "not found" in line


def test_out_path_with_escapes_is_printed_escaped(tmp_path: Path) -> None:
    proc = run(
        "run", str(write_case1(tmp_path)), "--out", "o\x1b[2J", "--duration", "0.05",
        "--quiet", "--no-plots", "--no-replay", cwd=tmp_path,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert "\x1b" not in proc.stdout and "o\\x1b[2J" in proc.stdout
    assert check_outputs(tmp_path / "o\x1b[2J") is not None
