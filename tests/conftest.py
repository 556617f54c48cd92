"""Shared pytest setup: headless Debian Chromium for dash_duo, and a private upload cache.

The browser tests use Debian's ``chromium`` and ``chromium-driver`` packages
(``/usr/bin/chromium`` and ``/usr/bin/chromedriver``; ``scripts/test.sh`` installs them where they
are missing). Selenium is pointed at that chromedriver through ``SE_CHROMEDRIVER``, so Selenium
Manager never tries to download a driver.
"""

import os
import shutil
import tempfile

_CHROMIUM = os.environ.get("DASH_TEST_CHROMEPATH") or shutil.which("chromium") or "/usr/bin/chromium"
_DRIVER = os.environ.get("SE_CHROMEDRIVER") or shutil.which("chromedriver") or "/usr/bin/chromedriver"
os.environ["SE_CHROMEDRIVER"] = _DRIVER
os.environ.setdefault("SE_OFFLINE", "true")
os.environ.setdefault("DAMPVIZ_CACHE_DIR", tempfile.mkdtemp(prefix="dampviz-test-cache-"))

CHROME_ARGS = ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
               "--disable-background-networking", "--window-size=1920,1080")


def chrome_options():
    """ChromeOptions for Debian's Chromium, headless (also used for a second browser session)."""
    from selenium.webdriver.chrome.options import Options

    options = Options()
    options.binary_location = _CHROMIUM
    for arg in CHROME_ARGS:
        options.add_argument(arg)
    return options


def pytest_setup_options():
    """dash[testing] hook: the options of the browser that dash_duo starts."""
    return chrome_options()
