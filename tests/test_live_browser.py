"""The live view, the replay and report.html in a real browser: headless Chromium (Debian's
package) driven by playwright.

One short run of ``configs/paper_rendered.yaml`` (the camera renders its image: the page
gets the image the server renders from the recorded pose) with ``--live``: the page sees the
top view, the camera image and the phase change (cross to search at 12.1 s) while the run
goes, pauses and resumes it, survives a closed page, and says when the run ended. The run's
folder is then served by ``quadtrack view`` (the slider, the play button) and its
``report.html`` is opened from the file system. A run of the master's test FMUs gets the
variables the user picks. Every wait is on a condition of the page, with a bound.
"""

from __future__ import annotations

import pytest

from tests.live_helpers import Browser, Served, require_browser

WAIT = 240_000  # [ms] the bound of any wait on the page (a loaded machine is slow)
STOP = "13.5"  # [s] the phase changes from cross to search at 12.09 s


@pytest.fixture(scope="module")
def browser():
    require_browser()
    opened = Browser()
    yield opened
    opened.close()


@pytest.fixture(scope="module")
def live_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("live") / "run"
    served = Served("run", "configs/paper_rendered.yaml", "--stop", STOP, "--out", str(out),
                    "--live", "0", "--quiet")  # fmt: skip
    yield served, out
    served.kill()


def time_of(page) -> float:
    text = page.inner_text("#time")
    return float(text.split()[0]) if text[:1].isdigit() else -1.0


def canvas(page, name: str) -> str:
    return page.evaluate(f"document.getElementById('{name}').toDataURL()")


def drawn(page, name: str) -> int:
    """Pixels of canvas ``name`` that are not its background (of 1 in 16 sampled)."""
    return page.evaluate(f"""(() => {{
        const c = document.getElementById('{name}'), g = c.getContext('2d');
        const d = g.getImageData(0, 0, c.width, c.height).data;
        let n = 0;
        for (let i = 0; i < d.length; i += 64) if (d[i+3] > 0 && (d[i] < 200 || d[i+1] < 200)) n++;
        return n; }})()""")


def test_the_live_page_follows_the_run_pauses_and_resumes(browser, live_run, tmp_path):
    served, _out = live_run
    assert served.first.startswith("live view: http://127.0.0.1:")
    page = browser.page(served.url)
    page.wait_for_function("document.getElementById('state').textContent === 'running'",
                           timeout=WAIT)  # fmt: skip
    page.wait_for_function("parseFloat(document.getElementById('time').textContent) > 1",
                           timeout=WAIT)  # fmt: skip
    assert page.inner_text("#phase").lower() == "cross"
    # the camera's image: rendered by the server from the recorded pose
    page.wait_for_function(
        "document.getElementById('camera-caption').textContent.startsWith('image at t =')",
        timeout=WAIT,
    )
    assert drawn(page, "top") > 20 and drawn(page, "camera") > 1000
    top, camera, t = canvas(page, "top"), page.inner_text("#camera-caption"), time_of(page)
    page.wait_for_function(f"parseFloat(document.getElementById('time').textContent) > {t + 1}",
                           timeout=WAIT)  # fmt: skip
    page.wait_for_function(f"document.getElementById('camera-caption').textContent !== "
                           f"{camera!r}", timeout=WAIT)  # fmt: skip
    assert canvas(page, "top") != top  # the top view moved on
    # pause: the run is held (its time stays), then resumed
    page.click("#pause")
    page.wait_for_function("document.getElementById('state').textContent === 'paused'",
                           timeout=WAIT)  # fmt: skip
    held = time_of(page)
    page.wait_for_timeout(1500)  # an interval in which nothing may happen, not a wait for it
    assert time_of(page) == held and page.inner_text("#pause") == "Resume"
    page.click("#pause")
    page.wait_for_function(f"parseFloat(document.getElementById('time').textContent) > {held}",
                           timeout=WAIT)  # fmt: skip
    # the page closed and opened again mid-run: it gets the run from its start
    page.close()
    page = browser.page(served.url)
    page.wait_for_function("document.getElementById('state').textContent === 'running'",
                           timeout=WAIT)  # fmt: skip
    assert drawn(page, "top") > 20
    # the phase changes while the run goes
    page.wait_for_function("document.getElementById('phase').textContent === 'search'",
                           timeout=WAIT)  # fmt: skip
    assert page.locator("#errors .uplot").count() == 6
    page.screenshot(path=str(tmp_path / "live.png"), full_page=True)
    assert (tmp_path / "live.png").stat().st_size > 20_000
    # the run ends: the page says so, the server ends with it
    page.wait_for_function("document.getElementById('state').textContent === 'ended'",
                           timeout=WAIT)  # fmt: skip
    status, _out, err = served.wait()
    assert status == 0, err[-2000:]
    assert not browser.errors, browser.errors


def test_view_replays_the_run_with_a_slider(browser, live_run, tmp_path):
    served, out = live_run
    status, _out, err = served.wait()
    assert status == 0, err[-2000:]
    view = Served("view", str(out), "--port", "0")
    try:
        assert view.first.startswith("view: http://127.0.0.1:")
        page = browser.page(view.url)
        page.wait_for_function("document.getElementById('state').textContent === 'replay'",
                               timeout=WAIT)  # fmt: skip
        page.wait_for_function("document.getElementById('phase').textContent === 'search'",
                               timeout=WAIT)  # fmt: skip
        full = canvas(page, "top")
        page.fill("#slider", "300")
        page.dispatch_event("#slider", "input")
        page.wait_for_function("document.getElementById('phase').textContent === 'cross'",
                               timeout=WAIT)  # fmt: skip
        t = time_of(page)
        assert 3.5 < t < 4.6 and canvas(page, "top") != full
        # the camera's image at the slider's time, rendered on request
        caption = "document.getElementById('camera-caption').textContent"
        page.wait_for_function(f"{caption}.startsWith('image at t = 4') || "
                               f"{caption}.startsWith('image at t = 3')", timeout=WAIT)  # fmt: skip
        page.click("#play")
        page.wait_for_function(f"parseFloat(document.getElementById('time').textContent) > {t + 1}",
                               timeout=WAIT)  # fmt: skip
        page.click("#play")
        files = page.locator("#files a").all_inner_texts()
        assert "report.html" in files and "result.csv" in files
        page.screenshot(path=str(tmp_path / "view.png"), full_page=True)
        assert (tmp_path / "view.png").stat().st_size > 20_000
        assert not browser.errors, browser.errors
        page.close()  # before the server ends (else the page tries to reconnect)
    finally:
        status, _out, err = view.interrupt()
    assert status == 130 and "Traceback" not in err


def test_the_report_opens_from_the_file_system(browser, live_run, tmp_path):
    served, out = live_run
    served.wait()
    report = out / "report.html"
    before = len(browser.requests)
    page = browser.page(report.as_uri())
    page.wait_for_function("document.querySelectorAll('.uplot').length >= 12", timeout=WAIT)
    assert page.locator("table.metrics tr").count() > 10
    assert page.inner_text("#phase").lower() == "search"
    page.fill("#slider", "100")
    page.dispatch_event("#slider", "input")
    page.wait_for_function("document.getElementById('phase').textContent === 'cross'",
                           timeout=WAIT)  # fmt: skip
    asked = browser.requests[before:]
    assert asked == [report.as_uri()], asked  # everything inline: nothing else fetched
    page.screenshot(path=str(tmp_path / "report.png"), full_page=True)
    assert not browser.errors, browser.errors


def test_any_config_gets_the_variables_picked(browser, test_fmus, tmp_path):
    config = tmp_path / "chain.yaml"
    config.write_text(
        "experiment: {stop: 3.0, step: 0.001}\n"
        "components:\n"
        f"  src: {{fmu: '{test_fmus['QttIntegrator']}', start: {{u: 1.0}}}}\n"
        f"  gain: {{fmu: '{test_fmus['QttGain']}', parameters: {{k: 2.0}}}}\n"
        "connections: ['src.y -> gain.u']\n"
        "record: {interval: 0.01, variables: [src.y, src.count, gain.y]}\n"
    )
    served = Served("run", str(config), "--out", str(tmp_path / "out"), "--live", "0",
                    "--realtime", "1", "--quiet")  # fmt: skip
    try:
        page = browser.page(served.url)
        page.wait_for_function("document.getElementById('state').textContent === 'running'",
                               timeout=WAIT)  # fmt: skip
        assert page.locator("#top-panel").is_hidden()  # no mission: no top view
        assert page.locator("#var-charts .uplot").count() == 3  # the first variables
        page.locator("#var-charts .close").first.click()
        assert page.locator("#var-charts .uplot").count() == 2
        page.fill("#var-input", "src.y")
        page.click("#var-add")
        assert page.locator("#var-charts .uplot").count() == 3
        page.wait_for_function("document.getElementById('state').textContent === 'ended'",
                               timeout=WAIT)  # fmt: skip
    finally:
        status, _out, err = served.wait()
    assert status == 0, err[-2000:]
    assert not browser.errors, browser.errors
