"""The HTML report in a real headless browser (Debian's chromium, driven over the DevTools
protocol): every figure renders, nothing is fetched from the network, no console error."""

import base64
import json
import shutil
import urllib.request

import pytest

from workflow_support import DevTools, chromium_exe, start_chromium, stop_chromium, tiny_campaign

pytestmark = [pytest.mark.workflow, pytest.mark.browser]
N_FIGURES = 8


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    exe = chromium_exe()
    if exe is None:
        pytest.skip("no chromium binary on PATH (apt-get install chromium)")
    proc, ws = start_chromium(exe, tmp_path_factory.mktemp("chromium-profile"))
    try:
        yield ws.split("/devtools/")[0].replace("ws://", "http://")
    finally:
        stop_chromium(proc)


def open_page(http: str) -> DevTools:
    with urllib.request.urlopen(f"{http}/json/list", timeout=30) as reply:
        pages = [t for t in json.load(reply) if t["type"] == "page"]
    return DevTools(pages[0]["webSocketDebuggerUrl"])


def test_report_renders_every_figure_without_errors(browser, tmp_path):
    report = tiny_campaign() / "results" / "tiny" / "report.html"
    page = open_page(browser)
    try:
        for domain in ("Page", "Runtime", "Log", "Network"):
            page.call(f"{domain}.enable")
        page.call("Page.navigate", url=report.as_uri())
        page.wait_for("Page.loadEventFired")
        images = page.call("Runtime.evaluate", returnByValue=True, expression="""
            Array.from(document.images).map(i => ({alt: i.alt, complete: i.complete,
              w: i.naturalWidth, h: i.naturalHeight}))""")["result"]["value"]
        rows = page.call("Runtime.evaluate", returnByValue=True,
                         expression="document.querySelectorAll('#cases tbody tr').length")
        shot = page.call("Page.captureScreenshot", format="png", captureBeyondViewport=True)
    finally:
        page.close()
    assert len(images) == N_FIGURES, images
    for img in images:
        assert img["complete"] and img["w"] > 0 and img["h"] > 0, img
    assert rows["result"]["value"] == 4
    errors = [e for e in page.events
              if e.get("method") == "Runtime.exceptionThrown"
              or (e.get("method") == "Runtime.consoleAPICalled"
                  and e["params"]["type"] in ("error", "assert"))
              or (e.get("method") == "Log.entryAdded"
                  and e["params"]["entry"]["level"] == "error")]
    assert not errors, errors
    fetched = [e["params"]["request"]["url"] for e in page.events
               if e.get("method") == "Network.requestWillBeSent"]
    assert all(u.startswith(("file:", "data:")) for u in fetched), fetched
    png = base64.b64decode(shot["data"])
    assert png.startswith(b"\x89PNG")
    (tmp_path / "report.png").write_bytes(png)
    keep = report.parent / "report-screenshot.png"
    shutil.copy(tmp_path / "report.png", keep)
    print(f"screenshot: {tmp_path / 'report.png'}")
