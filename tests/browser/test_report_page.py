"""report.html in a real headless browser (Debian's chromium and chromedriver, installed by .ci/run): every
figure loads, the page has its text, and it is not blank."""

import os
import shutil

import pytest

from agents.studies.service import Service
from ridegym.apps.report import report

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
CHROMEDRIVER = shutil.which("chromedriver")
REQUIRED = os.environ.get("RIDEGYM_REQUIRE_BROWSER") == "1"  # .ci/run sets it: there a missing browser fails


def _driver():
    if not (CHROMIUM and CHROMEDRIVER):
        if REQUIRED:
            pytest.fail("chromium and chromedriver are required (apt-get install chromium chromium-driver)")
        pytest.skip("no chromium/chromedriver here (apt-get install chromium chromium-driver)")
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service as DriverService
    except ImportError:
        if REQUIRED:
            raise
        pytest.skip("selenium is not installed (pip install -e '.[test]')")
    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
              "--disable-background-networking", "--disable-component-update", "--disable-sync",
              "--disable-dev-shm-usage", "--window-size=1200,900"):
        opts.add_argument(a)
    return webdriver.Chrome(service=DriverService(CHROMEDRIVER), options=opts)


def test_report_html_renders_with_every_figure(tmp_path):
    out = tmp_path / "rep"
    report(str(out), seats=("rigid", "passive"), roads="BC", duration_s=8.0, progress=False, design=False,
           service=Service(order=1, road_seeds=(0, 1), oversampling=1.2, human_cov=0.0))
    driver = _driver()
    try:
        driver.get((out / "report.html").as_uri())
        images = driver.execute_script(
            "return Array.from(document.images).map(i => [i.alt, i.complete, i.naturalWidth, i.naturalHeight]);")
        assert len(images) == 5
        for alt, complete, w, h in images:
            assert complete and w > 100 and h > 100, f"figure {alt} did not load ({w} x {h})"
        text = driver.execute_script("return document.body.innerText;")
        assert "Robust-seat evaluation report" in text and "sigma by group" in text and len(text) > 2000
        assert driver.execute_script("return document.querySelector('a[href=\"results.json\"]') !== null;")
        # every table, the headline's first, fits the page's width (no table runs off the 1000 px body)
        widths = driver.execute_script(
            "const b = document.body.clientWidth; return Array.from(document.querySelectorAll('table'))"
            ".map(t => [t.scrollWidth, b]);")
        assert widths and all(w <= b for w, b in widths), widths
        png = driver.get_screenshot_as_png()
    finally:
        driver.quit()
    from io import BytesIO

    import matplotlib.image as mpimg

    img = mpimg.imread(BytesIO(png), format="png")
    assert img.shape[0] > 500 and img.std() > 0.05  # not a blank page
