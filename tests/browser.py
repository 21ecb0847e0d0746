"""A real headless Chromium for the tests of the HTML pages (tests/test_html.py), and the
screenshot of a page in docs: ``python tests/browser.py PAGE.html OUT.png [--click PICK]``.

Debian's ``chromium`` and ``chromium-driver`` (``.ci/run`` installs them where they are
absent); :func:`available` says why not where they are not there.
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

CHROMIUM = Path("/usr/bin/chromium")
CHROMEDRIVER = Path("/usr/bin/chromedriver")
#: Chromium's switches: headless, no sandbox (CI runs as root), and no network of its own.
SWITCHES = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
            "--disable-background-networking", "--disable-component-update", "--disable-sync",
            "--disable-dev-shm-usage", "--hide-scrollbars")


def available() -> str | None:
    """Why no browser test can run here (None: it can)."""
    for path in (CHROMIUM, CHROMEDRIVER):
        if not path.exists():
            return f"{path} is not installed (apt-get install chromium chromium-driver)"
    try:
        import selenium  # noqa: F401
    except ImportError:
        return "selenium is not installed (pip install -e '.[test]')"
    return None


@contextmanager
def chromium(width: int = 1400, height: int = 1000):
    """A Selenium driver of a fresh headless Chromium (its own profile folder, removed
    after), logging the page's console."""
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    profile = tempfile.mkdtemp(prefix="hlevo-chromium-")
    options = webdriver.ChromeOptions()
    options.binary_location = str(CHROMIUM)
    for switch in SWITCHES:
        options.add_argument(switch)
    options.add_argument(f"--user-data-dir={profile}")
    options.add_argument(f"--window-size={width},{height}")
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(str(CHROMEDRIVER)), options=options)
    try:
        yield driver
    finally:
        driver.quit()
        shutil.rmtree(profile, ignore_errors=True)


def open_page(driver, page: Path, timeout: float = 20.0) -> None:
    """Load ``page`` (file://) and wait until its front is drawn."""
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support import expected_conditions as ec
    from selenium.webdriver.support.ui import WebDriverWait

    driver.get(Path(page).resolve().as_uri())
    WebDriverWait(driver, timeout).until(
        ec.presence_of_element_located((By.CSS_SELECTOR, "#front .scatterlayer path.point")))


def front_points(driver) -> list:
    """The front trace's markers (the first scatter trace of ``#front``), in row order."""
    from selenium.webdriver.common.by import By

    trace = driver.find_elements(By.CSS_SELECTOR, "#front .scatterlayer .trace")[0]
    return trace.find_elements(By.CSS_SELECTOR, "path.point")


def click_point(driver, point, timeout: float = 10.0) -> str:
    """Click a marker as a person does (the pointer onto it, then a click) and return the
    profile panel's title once it changed."""
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By

    title = driver.find_element(By.ID, "profile-title")
    before = title.text
    driver.execute_script("arguments[0].scrollIntoView({block: 'center'});", point)
    ActionChains(driver).move_to_element(point).pause(0.3).click().perform()
    end = time.monotonic() + timeout
    while title.text == before and time.monotonic() < end:
        time.sleep(0.05)
    return title.text


def severe_console(driver) -> list[dict]:
    """The page's console messages of level SEVERE (errors) since the last call."""
    return [entry for entry in driver.get_log("browser") if entry["level"] == "SEVERE"]


def full_screenshot(driver, out: Path) -> Path:
    """A screenshot of the whole page: the window grown to the page's height first."""
    for _ in range(3):  # plotly redraws for each new size, which may move the page's end
        width = driver.execute_script("return document.documentElement.scrollWidth")
        height = driver.execute_script("return document.documentElement.scrollHeight")
        driver.set_window_size(max(width, 1200), height + 140)  # the window's own bars
        driver.execute_script("window.scrollTo(0, 0)")
        time.sleep(0.5)
    driver.save_screenshot(str(out))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("page")
    parser.add_argument("out")
    parser.add_argument("--click", metavar="PICK", help="click this pick's marker first")
    parser.add_argument("--width", type=int, default=1400)
    args = parser.parse_args()
    with chromium(args.width) as driver:
        open_page(driver, Path(args.page))
        if args.click:
            import hlevo

            row = hlevo.load_run(Path(args.page).parent).row(args.click)
            print(click_point(driver, front_points(driver)[row]))
            from selenium.webdriver.common.action_chains import ActionChains
            from selenium.webdriver.common.by import By

            # the pointer off the front: its labels, not the hover box, in the picture
            ActionChains(driver).move_to_element(driver.find_element(By.TAG_NAME, "h1")).perform()
        full_screenshot(driver, Path(args.out))
        for entry in severe_console(driver):
            print("console:", entry["message"])
    from PIL import Image

    Image.open(args.out).convert("RGB").save(args.out, optimize=True)  # no alpha: smaller


if __name__ == "__main__":
    main()
