"""A headless Chromium driven over the DevTools protocol, for page tests and screenshots.

    with Browser() as browser:
        page = browser.open('file:///.../report.html', width=1280, height=900)
        page.wait_for("document.querySelector('#eval') !== null")
        page.evaluate('document.title'); page.screenshot('shot.png')
        page.errors          # console.error calls, uncaught exceptions, failed loads

Chromium is Debian's package (/usr/bin/chromium; scripts/setup_browser.sh installs it). It
runs with no network of its own (no background connections, no component updates) and a
fresh profile; the protocol goes over a local WebSocket (the websockets package).
"""

from __future__ import annotations

import base64
import contextlib
import itertools
import json
import os
import pathlib
import shutil
import subprocess
import tempfile
import time
import urllib.request

CHROMIUM_FLAGS = ('--headless', '--no-sandbox', '--disable-gpu', '--disable-quic',
                  '--no-first-run', '--disable-background-networking',
                  '--disable-component-update', '--disable-sync', '--hide-scrollbars',
                  '--remote-debugging-port=0', '--remote-allow-origins=*')


class BrowserError(RuntimeError):
    pass


def find_chromium() -> str | None:
    """The Chromium executable (RL_NAV_CHROMIUM, else chromium on PATH), or None."""
    return os.environ.get('RL_NAV_CHROMIUM') or shutil.which('chromium') or \
        shutil.which('chromium-browser')


class Page:
    """One tab: navigation, script evaluation, screenshots and the errors it logged."""

    def __init__(self, ws):
        self._ws = ws
        self._ids = itertools.count(1)
        self.errors: list[str] = []
        self.console: list[str] = []
        self._events: list[dict] = []

    def call(self, method: str, timeout: float = 30.0, **params) -> dict:
        """Send a DevTools command and return its result (events seen meanwhile are kept)."""
        ident = next(self._ids)
        self._ws.send(json.dumps({'id': ident, 'method': method, 'params': params}))
        deadline = time.monotonic() + timeout
        while True:
            message = json.loads(self._ws.recv(timeout=max(deadline - time.monotonic(), 0.01)))
            if message.get('id') == ident:
                if 'error' in message:
                    raise BrowserError(f"{method}: {message['error']}")
                return message.get('result', {})
            self._event(message)

    def _event(self, message: dict):
        method, params = message.get('method'), message.get('params', {})
        self._events.append(message)
        if method == 'Runtime.consoleAPICalled':
            text = ' '.join(str(a.get('value', a.get('description', '')))
                            for a in params.get('args', []))
            self.console.append(f"{params.get('type')}: {text}")
            if params.get('type') in ('error', 'assert'):
                self.errors.append(f'console.error: {text}')
        elif method == 'Runtime.exceptionThrown':
            details = params.get('exceptionDetails', {})
            text = details.get('exception', {}).get('description') or details.get('text')
            self.errors.append(f'uncaught exception: {text}')
        elif method == 'Log.entryAdded' and params.get('entry', {}).get('level') == 'error':
            entry = params['entry']
            self.errors.append(f"{entry.get('source')}: {entry.get('text')} "
                               f"{entry.get('url', '')}")

    def pump(self, seconds: float):
        """Collect events for a while (scripts still running after the load event)."""
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            try:
                self._event(json.loads(self._ws.recv(timeout=deadline - time.monotonic())))
            except TimeoutError:
                break

    def navigate(self, url: str, timeout: float = 30.0):
        self.call('Page.navigate', url=url)
        deadline = time.monotonic() + timeout
        while not any(e.get('method') == 'Page.loadEventFired' for e in self._events):
            if time.monotonic() > deadline:
                raise BrowserError(f'{url}: no load event in {timeout:.0f} s')
            try:
                self._event(json.loads(self._ws.recv(timeout=deadline - time.monotonic())))
            except TimeoutError:
                pass

    def evaluate(self, expression: str):
        """The JSON value of a JavaScript expression in the page (BrowserError if it throws)."""
        result = self.call('Runtime.evaluate', expression=expression, returnByValue=True,
                           awaitPromise=True)
        if 'exceptionDetails' in result:
            raise BrowserError(f'{expression!r}: {result["exceptionDetails"].get("text")}')
        return result.get('result', {}).get('value')

    def wait_for(self, expression: str, timeout: float = 30.0, poll: float = 0.25):
        """Poll until the expression is truthy; BrowserError naming it on timeout."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            value = self.evaluate(expression)
            if value:
                return value
            self.pump(poll)
        raise BrowserError(f'{expression!r} still false after {timeout:.0f} s')

    def screenshot(self, path, full_page: bool = False) -> pathlib.Path:
        params = {'format': 'png'}
        if full_page:
            params['captureBeyondViewport'] = True
            metrics = self.call('Page.getLayoutMetrics')['cssContentSize']
            params['clip'] = {'x': 0, 'y': 0, 'width': metrics['width'],
                              'height': metrics['height'], 'scale': 1}
        data = self.call('Page.captureScreenshot', **params)['data']
        path = pathlib.Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(base64.b64decode(data))
        return path


class Browser:
    """A headless Chromium process with a throwaway profile; open() gives a Page."""

    def __init__(self, executable: str | None = None, timeout: float = 30.0):
        self.executable = executable or find_chromium()
        if not self.executable:
            raise BrowserError('Chromium not found: run scripts/setup_browser.sh (Debian '
                               'package chromium) or set RL_NAV_CHROMIUM')
        self.timeout = timeout
        self._profile = tempfile.mkdtemp(prefix='rl_nav_chromium_')
        self._proc = None
        self._sockets = contextlib.ExitStack()

    def __enter__(self):
        self._proc = subprocess.Popen(
            [self.executable, *CHROMIUM_FLAGS, f'--user-data-dir={self._profile}',
             'about:blank'], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        port_file = pathlib.Path(self._profile) / 'DevToolsActivePort'
        deadline = time.monotonic() + self.timeout
        while not (port_file.exists() and port_file.read_text().strip()):
            if self._proc.poll() is not None or time.monotonic() > deadline:
                self.close()
                raise BrowserError(f'{self.executable} did not start its DevTools endpoint')
            time.sleep(0.05)
        self.port = int(port_file.read_text().split()[0])
        return self

    def open(self, url: str, width: int = 1280, height: int = 900) -> Page:
        from websockets.sync.client import connect
        request = urllib.request.Request(f'http://127.0.0.1:{self.port}/json/new?about:blank',
                                         method='PUT')
        with urllib.request.urlopen(request, timeout=self.timeout) as response:
            target = json.loads(response.read())
        ws = self._sockets.enter_context(connect(target['webSocketDebuggerUrl'],
                                                 max_size=None, open_timeout=self.timeout))
        page = Page(ws)
        for domain in ('Page.enable', 'Runtime.enable', 'Log.enable'):
            page.call(domain)
        page.call('Emulation.setDeviceMetricsOverride', width=width, height=height,
                  deviceScaleFactor=1, mobile=False)
        page.navigate(url, self.timeout)
        return page

    def close(self):
        self._sockets.close()
        if self._proc is not None and self._proc.poll() is None:
            self._proc.terminate()
            try:
                self._proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self._proc.kill()
                self._proc.wait()
        shutil.rmtree(self._profile, ignore_errors=True)

    def __exit__(self, *exc):
        self.close()
