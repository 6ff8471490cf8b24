"""Headless Chromium for the page tests (the explorer, the docs site), driven by selenium.

:func:`chromium` starts Debian's ``chromium`` with its ``chromedriver`` (``.ci/run`` installs both when
missing) and yields a :class:`Browser` that records what a page asked the network for and what it logged
to the JavaScript console, so a test can fail on any request that leaves the machine and on any console
error. Nothing is downloaded: selenium is given both binaries and never looks for a browser of its own.
"""
from __future__ import annotations

import contextlib
import json
import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

import pytest

#: Schemes a self-contained page may load from: its own file, inline data and object URLs.
LOCAL_SCHEMES = ("file:", "data:", "blob:", "about:", "chrome:", "devtools:")

_FLAGS = ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--disable-quic",
          "--no-first-run", "--disable-background-networking", "--disable-component-update",
          "--disable-sync", "--disable-extensions", "--disable-default-apps", "--mute-audio",
          "--allow-file-access-from-files", "--window-size=1400,1000")


def _binary(*names: str) -> str | None:
    for name in names:
        found = shutil.which(name) or (name if os.path.isfile(name) else None)
        if found:
            return found
    return None


def chromium_binaries() -> tuple[str, str]:
    """(chromium, chromedriver) paths. When either is missing the page tests fail in CI (``$CI`` set:
    ``.ci/run`` installs both, so a missing browser there is a broken set-up) and are skipped elsewhere,
    with the packages to install named."""
    browser = _binary("chromium", "chromium-browser", "/usr/bin/chromium")
    driver = _binary("chromedriver", "/usr/bin/chromedriver")
    if browser is None or driver is None:
        why = ("headless Chromium is needed for the page tests: install the Debian packages chromium and "
               "chromium-driver (.ci/run does)")
        (pytest.fail if os.environ.get("CI") else pytest.skip)(why)
    return browser, driver


@dataclass
class Browser:
    """A running headless Chromium: ``driver`` is the selenium WebDriver."""

    driver: object

    def _events(self) -> list[dict]:
        out = []
        for entry in self.driver.get_log("performance"):
            try:
                out.append(json.loads(entry["message"])["message"])
            except (KeyError, ValueError):
                continue
        return out

    def requests(self) -> list[str]:
        """URLs the page requested since the last call (network and file loads alike)."""
        return [e["params"]["request"]["url"] for e in self._events()
                if e.get("method") == "Network.requestWillBeSent"]

    def console_errors(self) -> list[str]:
        """Console messages at level SEVERE since the last call (JavaScript errors, failed loads)."""
        return [e["message"] for e in self.driver.get_log("browser") if e.get("level") == "SEVERE"]

    @staticmethod
    def external(urls) -> list[str]:
        """The URLs of ``urls`` that would leave the machine (any scheme but file, data, blob...)."""
        return [u for u in urls if not u.startswith(LOCAL_SCHEMES)]

    def open(self, path_or_url) -> None:
        """Load a local file (a path) or a URL and wait for the document to finish loading."""
        url = Path(path_or_url).resolve().as_uri() if not str(path_or_url).startswith(("file:", "http")) \
            else str(path_or_url)
        self._events()                      # drop what the start page logged
        self.driver.get_log("browser")
        self.driver.get(url)


@contextlib.contextmanager
def chromium(width: int = 1400, height: int = 1000):
    """Start headless Chromium with a fresh profile; yield a :class:`Browser`; always quit it."""
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    browser, driver = chromium_binaries()
    opts = webdriver.ChromeOptions()
    opts.binary_location = browser
    profile = tempfile.mkdtemp(prefix="hexa_sym_chromium_")
    for flag in _FLAGS:
        opts.add_argument(flag)
    opts.add_argument(f"--window-size={width},{height}")
    opts.add_argument(f"--user-data-dir={profile}")
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL", "performance": "ALL"})
    drv = webdriver.Chrome(service=Service(executable_path=driver), options=opts)
    try:
        drv.set_page_load_timeout(60)
        yield Browser(drv)
    finally:
        drv.quit()
        shutil.rmtree(profile, ignore_errors=True)
