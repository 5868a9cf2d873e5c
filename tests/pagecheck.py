"""Checks of a run's report page in headless Chromium, shared by the report and demo tests."""

import re

from rl_nav_harness.browser import Browser


def lookup(summary, key):
    for part in key.split('.'):
        summary = summary[part]
    return summary


def check_page(run, summary, screenshot):
    """Open run/report.html in Chromium; assert it matches summary; the checked keys."""
    page_text = (run / 'report.html').read_text()
    assert not re.search(r'(src|href)="(https?:)?//', page_text)   # nothing fetched
    assert '<script' not in page_text
    with Browser() as browser:
        page = browser.open((run / 'report.html').as_uri(), 1100, 900)
        page.pump(0.5)
        shown = page.evaluate("[...document.querySelectorAll('[data-key]')].map("
                              "e => [e.dataset.key, e.dataset.value, e.textContent])")
        images = page.evaluate("[...document.images].map(i => [i.alt, i.naturalWidth])")
        headings = page.evaluate("[...document.querySelectorAll('h2')].map(h => h.textContent)")
        page.screenshot(screenshot, full_page=True)
        assert page.errors == [], page.errors
    for key, value, text in shown:
        expected = lookup(summary, key)
        assert value == repr(expected), key
        if isinstance(expected, float) and 'rate' in key:
            assert text == f'{expected + 0.0:.1%}', (key, text)
    assert images and all(width > 0 for _, width in images), images
    assert screenshot.stat().st_size > 10_000
    return {key for key, _, _ in shown}, headings
