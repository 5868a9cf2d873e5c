#!/usr/bin/env python3
"""Screenshot of TensorBoard showing a run's curves (the README's picture): starts
`tensorboard --logdir <runs>` on a free localhost port, opens its time-series page in
headless Chromium (rl_nav_harness.browser), waits for the scalar cards and saves a PNG.

    python scripts/screenshot_tensorboard.py --logdir runs/demo --out docs/images/tensorboard.png
"""

import argparse
import socket
import subprocess
import sys
import time
import urllib.request

from rl_nav_harness.browser import Browser


def free_port() -> int:
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--logdir', default='runs')
    ap.add_argument('--out', default='runs/tensorboard.png', help='the picture (the README\'s '
                    'is docs/images/tensorboard.png: pass it to refresh that one)')
    ap.add_argument('--filter', default='charts/|eval/', help='tag filter (a regex)')
    ap.add_argument('--width', type=int, default=1400)
    ap.add_argument('--height', type=int, default=1000)
    args = ap.parse_args(argv)
    port = free_port()
    server = subprocess.Popen([sys.executable, '-m', 'tensorboard.main', '--logdir',
                               args.logdir, '--host', '127.0.0.1', '--port', str(port)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    url = f'http://127.0.0.1:{port}/'
    try:
        deadline = time.monotonic() + 60
        while True:
            try:
                urllib.request.urlopen(url + 'data/runs', timeout=2).read()
                break
            except OSError:
                if server.poll() is not None or time.monotonic() > deadline:
                    raise SystemExit('tensorboard did not start: '
                                     + server.stderr.read().decode()[-2000:])
                time.sleep(0.5)
        with Browser() as browser:
            page = browser.open(f'{url}?darkMode=false#timeseries', args.width, args.height)
            page.wait_for("document.querySelectorAll('scalar-card').length", timeout=60)
            page.evaluate("(() => { const box = [...document.querySelectorAll('input')]"
                          ".find(i => /tags/i.test(i.placeholder || '')); box.focus(); "
                          "return true; })()")
            page.call('Input.insertText', text=args.filter)
            for kind in ('keyDown', 'keyUp'):      # close the tag suggestions
                page.call('Input.dispatchKeyEvent', type=kind, key='Escape', code='Escape',
                          windowsVirtualKeyCode=27)
            page.evaluate("(() => { document.activeElement.blur(); const pane = document"
                          ".querySelector('button[aria-label=\"Close side pane\"]'); "
                          "if (pane) pane.click(); return true; })()")
            page.pump(2.0)
            cards = page.evaluate("document.querySelectorAll('scalar-card').length")
            page.wait_for("document.querySelectorAll('line-chart canvas, "
                          "line-chart svg').length > 0", timeout=60)
            page.pump(3.0)                       # let the charts draw their lines
            page.screenshot(args.out)
            print(f'{args.out}: {cards} scalar cards from {args.logdir}'
                  + (f'; page errors: {page.errors}' if page.errors else ''))
    finally:
        server.terminate()
        server.wait(timeout=10)


if __name__ == '__main__':
    main()
