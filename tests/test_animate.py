"""The page of `quadgait animate` in a real browser: headless Chromium (Debian's `chromium`
and `chromium-driver`, which scripts/test.sh installs) driven by selenium. Checked against
the run's own files, not the page's: the trace's contact columns at the row the page says
it draws, the trace's time of that row, and the run's halt in summary.json.

The page exposes what it draws: `#scene` carries `data-time` (the time shown),
`data-row` (the trace row of the frame drawn, 0 = the start) and `data-frame-time`; each
leg line (`line.leg[data-leg=LF]`) its `data-stance`; `body[data-playing]`; and
`window.quadgait.seek(t)` / `.pause()` jump like the timeline does."""

from __future__ import annotations

import json
import math
import shutil
import subprocess
import time
from pathlib import Path

import pandas as pd
import pytest

from selenium import webdriver
from selenium.common.exceptions import WebDriverException
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.action_chains import ActionChains
from selenium.webdriver.common.by import By
from selenium.webdriver.common.keys import Keys

LEGS = ["LF", "RF", "LH", "RH"]


def _browser() -> tuple[str, str]:
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    driver = shutil.which("chromedriver")
    if not chromium or not driver:
        pytest.fail("the browser tests need Chromium and its driver on PATH (Debian: apt-get "
                    "install chromium chromium-driver; scripts/test.sh installs them)")
    return chromium, driver


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory, cli: Path) -> Path:
    """The default ramp and a run that falls, each with its page beside it."""
    d = tmp_path_factory.mktemp("animate")
    subprocess.run([str(cli), "run", "--animate"], cwd=d, check=True, capture_output=True)
    (d / "falls.toml").write_text(
        'name = "falls"\nduration = 20.0\n[control]\nk_y = 500.0\nb_y = 70.0\n'
        '[switching]\nenabled = false\n[initial]\ngait = "gallop"\n'
        '[speed]\nprofile = "constant"\nvalue = 9.0\n')
    p = subprocess.run([str(cli), "run", "falls.toml", "-o", "out/falls", "--animate"], cwd=d,
                       capture_output=True, text=True)
    assert p.returncode == 3, p.stderr  # a fall, its files and page written
    return d / "out"


@pytest.fixture(scope="module")
def browser():
    chromium, driver_path = _browser()
    o = webdriver.ChromeOptions()
    o.binary_location = chromium
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
              "--window-size=1000,1000", "--hide-scrollbars"):
        o.add_argument(a)
    o.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    try:
        d = webdriver.Chrome(service=Service(driver_path), options=o)
    except WebDriverException as e:
        pytest.fail(f"Chromium did not start under chromedriver: {e}")
    d.set_page_load_timeout(60)
    yield d
    d.quit()


def _open(browser, page: Path) -> None:
    browser.get(page.as_uri())
    browser.get_log("browser")  # drop what an earlier page logged
    _wait(browser, lambda: browser.execute_script("return !!window.quadgait"))


def _wait(browser, cond, timeout: float = 20.0) -> None:
    deadline = time.monotonic() + timeout
    while not cond():
        assert time.monotonic() < deadline, "timed out waiting for the page"
        time.sleep(0.05)


def _shown_time(browser) -> float:
    text = browser.find_element(By.ID, "time").text  # "t = 12.340 s"
    return float(text.split("=")[1].split()[0])


def _keys(browser, *keys: str) -> None:
    ActionChains(browser).send_keys(*keys).perform()


def _drawn(browser) -> dict:
    scene = browser.find_element(By.ID, "scene")
    legs = {}
    for leg in LEGS:
        line = browser.find_element(By.CSS_SELECTOR, f"line.leg[data-leg={leg}]")
        legs[leg] = {
            "stance": line.get_attribute("data-stance"),
            "hip_y": float(line.get_attribute("y1")),
            "foot_y": float(line.get_attribute("y2")),
        }
    return {
        "row": int(scene.get_attribute("data-row")),
        "frame_time": float(scene.get_attribute("data-frame-time")),
        "time": float(scene.get_attribute("data-time")),
        "legs": legs,
    }


def test_the_page_loads_offline_without_console_errors_and_plays(browser, runs: Path) -> None:
    _open(browser, runs / "default-ramp.html")
    first = _shown_time(browser)
    _wait(browser, lambda: _shown_time(browser) > first + 0.2)
    assert browser.find_element(By.TAG_NAME, "body").get_attribute("data-playing") == "1"
    # Nothing fetched: the page is one file.
    resources = browser.execute_script(
        "return performance.getEntriesByType('resource').map(e => e.name)")
    assert resources == [], resources
    errors = [e for e in browser.get_log("browser") if e["level"] in ("SEVERE", "WARNING")]
    assert errors == [], errors


def test_the_figure_moves_the_space_key_pauses_and_the_arrows_move_time(browser, runs) -> None:
    _open(browser, runs / "default-ramp.html")
    scene = browser.find_element(By.ID, "scene")
    a = scene.screenshot_as_png
    t_a = _shown_time(browser)
    _wait(browser, lambda: _shown_time(browser) > t_a + 0.3)
    b = scene.screenshot_as_png
    assert a != b, "two times, one picture: the side view does not move"

    _keys(browser, Keys.SPACE)
    _wait(browser, lambda: browser.find_element(By.TAG_NAME, "body")
          .get_attribute("data-playing") == "0")
    paused = _shown_time(browser)
    time.sleep(0.5)
    assert _shown_time(browser) == paused, "space pauses: the time must stop"
    assert scene.screenshot_as_png == scene.screenshot_as_png

    _keys(browser, Keys.ARROW_RIGHT)
    assert math.isclose(_shown_time(browser), paused + 0.1, abs_tol=1.5e-3)
    _keys(browser, Keys.ARROW_RIGHT, Keys.ARROW_RIGHT, Keys.ARROW_LEFT)
    assert math.isclose(_shown_time(browser), paused + 0.2, abs_tol=1.5e-3)
    ActionChains(browser).key_down(Keys.SHIFT).send_keys(Keys.ARROW_RIGHT).key_up(Keys.SHIFT) \
        .perform()
    assert math.isclose(_shown_time(browser), paused + 1.2, abs_tol=1.5e-3)
    _keys(browser, Keys.HOME)
    assert _shown_time(browser) == 0.0
    _keys(browser, Keys.END)
    assert _shown_time(browser) == 74.0

    # Playback speed: up and down through 0.1x ... 4x, shown as text and in the menu.
    rate = browser.find_element(By.ID, "rate-text")
    _keys(browser, Keys.ARROW_UP)
    assert rate.text.startswith("2×")
    _keys(browser, Keys.ARROW_UP, Keys.ARROW_UP, Keys.ARROW_UP)
    assert rate.text.startswith("4×")
    _keys(browser, *[Keys.ARROW_DOWN] * 8)
    assert rate.text.startswith("0.1×")
    assert browser.find_element(By.ID, "rate").get_attribute("value") == "0.1"

    # Space again plays (from the start, the run having ended).
    _keys(browser, Keys.SPACE)
    t0 = _shown_time(browser)
    _wait(browser, lambda: _shown_time(browser) > t0)
    assert browser.find_element(By.TAG_NAME, "body").get_attribute("data-playing") == "1"


def test_clicking_the_timeline_jumps_there(browser, runs: Path) -> None:
    _open(browser, runs / "default-ramp.html")
    browser.execute_script("window.quadgait.pause()")
    tl = browser.find_element(By.ID, "timeline")
    w = tl.size["width"]
    # The plot spans x = 60 ... 945 of the 960-wide timeline, t = 0 ... 74 s.
    for frac in (0.25, 0.8):
        x = 60 + frac * (945 - 60)
        ActionChains(browser).move_to_element_with_offset(tl, int(x * w / 960 - w / 2), 0) \
            .click().perform()
        assert math.isclose(_shown_time(browser), frac * 74.0, abs_tol=0.2), frac


@pytest.mark.parametrize("t", [0.0, 3.03, 10.0, 30.0, 30.25, 45.5, 62.0, 70.0, 74.0])
def test_the_drawn_legs_are_the_runs_stance_legs(browser, runs: Path, t: float) -> None:
    trace = _trace(runs / "default-ramp")
    if browser.current_url != (runs / "default-ramp.html").as_uri():
        _open(browser, runs / "default-ramp.html")
    browser.execute_script(f"window.quadgait.pause(); window.quadgait.seek({t})")
    d = _drawn(browser)
    row = trace.iloc[d["row"]]
    # The frame drawn is a row of the trace at or before t, less than a frame (20 ms) back.
    assert math.isclose(d["frame_time"], row["time"], abs_tol=1e-6)
    assert row["time"] <= t + 1e-9 and t - row["time"] < 0.02 + 1e-9, (t, row["time"])
    assert d["time"] == pytest.approx(t, abs=1e-4)
    ground = float(browser.find_element(By.ID, "ground").get_attribute("y1"))
    for leg in LEGS:
        assert d["legs"][leg]["stance"] == str(int(row[f"contact_{leg}"])), (leg, t)
        assert d["legs"][leg]["hip_y"] < ground - 50, "the hip is well above the ground"
    # Drawn exactly at a frame (no interpolation), a stance foot is on the ground line and
    # its ground force arrow points up.
    browser.execute_script(f"window.quadgait.seek({d['frame_time']})")
    d = _drawn(browser)
    for leg in LEGS:
        if row[f"contact_{leg}"] == 1:
            assert d["legs"][leg]["foot_y"] == pytest.approx(ground, abs=0.6), (leg, t)
            arrow = browser.find_element(By.CSS_SELECTOR, f"line.force[data-leg={leg}]")
            if arrow.get_attribute("visibility") == "visible":
                assert float(arrow.get_attribute("y2")) < float(arrow.get_attribute("y1"))


def test_a_run_that_fell_plays_to_its_fall_and_says_so(browser, runs: Path) -> None:
    summary = json.loads((runs / "falls" / "summary.json").read_text())
    halt = summary["halted"]["time"]
    _open(browser, runs / "falls.html")
    banner = browser.find_element(By.ID, "halt")
    assert banner.is_displayed()
    assert f"stopped early at t = {halt:.3f} s" in banner.text and "fall" in banner.text
    _wait(browser, lambda: browser.find_element(By.TAG_NAME, "body")
          .get_attribute("data-playing") == "0", timeout=30)
    assert _shown_time(browser) == pytest.approx(halt, abs=1e-3)
    assert browser.get_log("browser") == []


_TRACES: dict[Path, pd.DataFrame] = {}


def _trace(run: Path) -> pd.DataFrame:
    if run not in _TRACES:
        _TRACES[run] = pd.read_csv(run / "trace.csv")
    return _TRACES[run]

