"""The documentation site: it builds with warnings as errors, its generated references cover the
code, and its pages load in a browser without a console error or a missing image.

The build (`mkdocs build --strict`, mkdocs.yml) checks every internal link and anchor and runs
the examples; it needs the docs extra (`pip install ".[docs]"`). The browser test drives
Debian's chromium through its chromedriver (`apt-get install chromium chromium-driver`); both
tests skip with the reason when what they need is missing, except that the browser test fails
where FIBER_DOCS_BROWSER_REQUIRED is set (.ci/run sets it after installing the browser). Set
FIBER_DOCS_SCREENSHOTS to a folder to keep a screenshot of every page the browser test opens.
"""

from __future__ import annotations

import functools
import http.server
import importlib.util
import os
import re
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
import yaml

pytestmark = pytest.mark.slow

REPO = Path(__file__).resolve().parents[1]
# the pages the browser opens: the home page, an API page, a results page with figures and an
# executed example with the figure it drew
PAGES = ["index.html", "reference/api/fiber/studies/paper/design/index.html",
         "results/paper/index.html", "examples/plot_fig7_desmin_content/index.html"]
BROWSER_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync",
                 "--window-size=1280,1600"]


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    if importlib.util.find_spec("mkdocs") is None:
        pytest.skip('the docs extra is not installed: pip install ".[docs]"')
    out = tmp_path_factory.mktemp("site")
    env = {**os.environ, "DISABLE_MKDOCS_2_WARNING": "true", "NO_MKDOCS_2_WARNING": "1"}
    t0 = time.monotonic()
    proc = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(out)],
                          cwd=REPO, env=env, capture_output=True, text=True)
    log = proc.stdout + proc.stderr
    assert proc.returncode == 0, f"mkdocs build --strict failed:\n{log[-6000:]}"
    print(f"mkdocs build --strict: {time.monotonic() - t0:.0f} s")
    return out


def _text(page: Path) -> str:
    return re.sub(r"<[^>]+>", "", page.read_text(encoding="utf-8"))


def test_every_module_has_an_api_page(site):
    modules = []
    for source in (REPO / "src").glob("fiber/**/*.py"):
        parts = source.relative_to(REPO / "src").with_suffix("").parts
        parts = parts[:-1] if parts[-1] == "__init__" else parts
        if not any(part.startswith("_") for part in parts):  # private modules have no page
            modules.append(parts)
    assert len(modules) > 50
    for parts in modules:
        page = site.joinpath("reference", "api", *parts, "index.html")
        assert page.is_file(), f"no API page for {'.'.join(parts)}"
        assert ".".join(parts) in _text(page)


def test_the_cli_page_shows_every_subcommand_and_option(site):
    from fiber.cli import _parser

    text = _text(site / "reference" / "cli" / "index.html")
    parser = _parser()
    (subparsers,) = [a for a in parser._actions if a.dest == "command"]
    for name, sub in subparsers.choices.items():
        assert f"fiber {name}" in text
        for action in sub._actions:
            for option in action.option_strings:
                assert option in text, f"fiber {name} {option} is not on the CLI page"


def test_the_config_page_lists_every_key_of_the_schema(site):
    schema = yaml.safe_load((REPO / "workflow" / "schemas" / "config.schema.yaml").read_text())
    html = (site / "reference" / "config" / "index.html").read_text(encoding="utf-8")
    for key, node in schema["properties"].items():
        assert f"<code>{key}</code>" in html or f'id="{key}"' in html, f"config key {key}"
        if "properties" not in node:
            continue
        # a block's keys are in its own section, named from the block
        section = re.sub(r"<[^>]+>", "", html.split(f'id="{key}"', 1)[1].split("<h2", 1)[0])
        for child in node["properties"]:
            assert child in section, f"config key {key}.{child} is not on the config page"


def test_the_examples_ran_and_drew_their_figures(site):
    for name in ("plot_fig7_desmin_content", "plot_fig4_passive_stagger"):
        html = (site / "examples" / name / "index.html").read_text(encoding="utf-8")
        images = re.findall(r'<img[^>]+src="([^"]+\.png)"', html)
        assert any("mkd_glr_" in src for src in images), f"{name} drew no figure"
        for src in images:
            assert (site / "examples" / name / src).resolve().is_file(), src
        assert "Traceback" not in html


@pytest.fixture(scope="module")
def server(site):
    handler = functools.partial(_QuietHandler, directory=str(site))
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{httpd.server_address[1]}"
    httpd.shutdown()
    httpd.server_close()


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    missing = pytest.fail if os.environ.get("FIBER_DOCS_BROWSER_REQUIRED") else pytest.skip
    chromium = shutil.which("chromium")
    driver_path = shutil.which("chromedriver")
    if chromium is None or driver_path is None:
        missing("Debian's chromium and chromedriver are not installed: "
                "apt-get install chromium chromium-driver")
    if importlib.util.find_spec("selenium") is None:
        missing('selenium is not installed: pip install ".[docs]"')
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = chromium  # Debian's browser: no browser or driver download
    for flag in BROWSER_FLAGS:
        options.add_argument(flag)
    options.add_argument(f"--user-data-dir={tmp_path_factory.mktemp('chromium-profile')}")
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(executable_path=driver_path), options=options)
    driver.set_page_load_timeout(60)
    yield driver
    driver.quit()


# every <img> loaded (eagerly, so one below the fold counts too), then the broken ones
BROKEN_IMAGES = """
const done = arguments[arguments.length - 1];
const images = Array.from(document.images);
images.forEach(img => { img.loading = "eager"; });
Promise.all(images.map(img => img.complete ? null :
    new Promise(ok => { img.onload = ok; img.onerror = ok; }))).then(() =>
  done(images.filter(img => img.naturalWidth === 0).map(img => img.currentSrc || img.src)));
"""


@pytest.mark.parametrize("page", PAGES)
def test_a_page_loads_without_console_errors_or_missing_images(server, browser, page):
    browser.get_log("browser")  # what an earlier page left
    browser.get(f"{server}/{page}")
    browser.set_script_timeout(30)
    broken = browser.execute_async_script(BROKEN_IMAGES)
    n_images = browser.execute_script("return document.images.length")
    errors = [e["message"] for e in browser.get_log("browser") if e["level"] == "SEVERE"]
    shots = os.environ.get("FIBER_DOCS_SCREENSHOTS")
    if shots:
        Path(shots).mkdir(parents=True, exist_ok=True)
        browser.save_screenshot(str(Path(shots) / (page.replace("/", "_") + ".png")))
    assert browser.title, f"{page}: no title"
    assert not errors, f"{page}: console errors: {errors}"
    assert not broken, f"{page}: images that did not load: {broken}"
    if page != PAGES[1]:  # the API page has no figure
        assert n_images > 0, f"{page}: no image at all"
