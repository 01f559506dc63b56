# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""Load HTML pages in headless Chromium and report what a person would see broken; keep a screenshot of each.

    python -m docs_tools.browser_check DIR [DIR ...] [--screenshots OUT]   # every *.html under each DIR

A small client of Chromium's DevTools protocol (``websocket-client``; the browser is Debian's ``chromium``).
Each folder is served by an HTTP server on 127.0.0.1 (as ``mkdocs serve`` would; the pages also open from
files) and every page is loaded in a fresh tab. A page fails on

* a console error or an uncaught exception (``Runtime.consoleAPICalled`` of type error or assert,
  ``Runtime.exceptionThrown``, ``Log.entryAdded`` at level error -- a resource that does not load);
* an image that did not load (``complete`` and ``naturalWidth > 0`` in the page);
* a link or image inside the served folder that leads to no file, or to a page without its ``#anchor``.

Links that leave the folder (``https:``, ``mailto:``) are not followed, and the browser resolves no host
name but 127.0.0.1 (``--host-resolver-rules``): nothing leaves loopback.
"""

from __future__ import annotations

import argparse
import base64
import functools
import http.server
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
import urllib.parse
import urllib.request
from dataclasses import dataclass, field
from pathlib import Path

CHROMIUM_NAMES = ('chromium', 'chromium-browser', 'google-chrome')
VIEWPORT = (1280, 1000)
LOAD_TIMEOUT_S = 60.0
SETTLE_S = 0.5                  # after the load event: late console messages, lazy images

# What the page reports about itself once loaded: images that did not load, every link and image target.
PAGE_PROBE = """(() => {
  const broken = [...document.images].filter(i => !(i.complete && i.naturalWidth > 0))
                                     .map(i => i.currentSrc || i.src || i.outerHTML.slice(0, 80));
  const targets = [...document.querySelectorAll('a[href]')].map(a => a.href)
      .concat([...document.images].map(i => i.src));
  const ids = [...document.querySelectorAll('[id], a[name]')].map(e => e.id || e.getAttribute('name'));
  return JSON.stringify({broken, targets, ids, title: document.title});
})()"""


class BrowserError(RuntimeError):
    """Chromium is missing, does not start, or does not answer."""


@dataclass
class PageResult:
    url: str
    path: Path
    title: str = ''
    problems: list = field(default_factory=list)
    screenshot: Path | None = None

    @property
    def ok(self) -> bool:
        return not self.problems


def find_chromium() -> str:
    for name in CHROMIUM_NAMES:
        found = shutil.which(name)
        if found:
            return found
    raise BrowserError('no Chromium found (' + ', '.join(CHROMIUM_NAMES) + '): apt-get install -y chromium')


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, format, *args):   # noqa: A002 -- the base class's signature
        pass


class _Server:
    """An HTTP server on 127.0.0.1 (a free port) for one folder, in a thread."""

    def __init__(self, root: Path):
        handler = functools.partial(_QuietHandler, directory=str(root))
        self.httpd = http.server.ThreadingHTTPServer(('127.0.0.1', 0), handler)
        self.base = f'http://127.0.0.1:{self.httpd.server_address[1]}/'
        self.thread = threading.Thread(target=self.httpd.serve_forever, daemon=True)
        self.thread.start()

    def close(self):
        self.httpd.shutdown()
        self.httpd.server_close()


class _Tab:
    """One DevTools page session: commands with ids, events collected while waiting."""

    def __init__(self, websocket_url: str):
        import websocket

        self.ws = websocket.create_connection(websocket_url, timeout=LOAD_TIMEOUT_S, suppress_origin=True,
                                              http_no_proxy=['127.0.0.1'])
        self.next_id = 0
        self.events = []

    def send(self, method: str, **params):
        self.next_id += 1
        self.ws.send(json.dumps({'id': self.next_id, 'method': method, 'params': params}))
        self.ws.settimeout(LOAD_TIMEOUT_S)
        deadline = time.monotonic() + LOAD_TIMEOUT_S
        while time.monotonic() < deadline:
            message = json.loads(self.ws.recv())
            if message.get('id') == self.next_id:
                if 'error' in message:
                    raise BrowserError(f'{method}: {message["error"]}')
                return message.get('result', {})
            self.events.append(message)
        raise BrowserError(f'{method}: no answer within {LOAD_TIMEOUT_S} s')

    def wait_for(self, method: str, timeout: float = LOAD_TIMEOUT_S):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if any(e.get('method') == method for e in self.events):
                return True
            self.ws.settimeout(max(0.05, deadline - time.monotonic()))
            try:
                self.events.append(json.loads(self.ws.recv()))
            except Exception:                # noqa: BLE001 -- a receive timeout: look again until the deadline
                pass
        return False

    def drain(self, seconds: float):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.ws.settimeout(max(0.01, end - time.monotonic()))
            try:
                self.events.append(json.loads(self.ws.recv()))
            except Exception:                # noqa: BLE001 -- nothing more came
                return

    def close(self):
        self.ws.close()


class Chromium:
    """Headless Chromium with remote debugging on 127.0.0.1; a context manager."""

    def __init__(self, executable: str | None = None):
        self.executable = executable or find_chromium()
        self.profile = tempfile.TemporaryDirectory(prefix='dct_chromium_')
        command = [self.executable, '--headless=new', '--no-sandbox', '--disable-gpu', '--no-first-run',
                   '--no-default-browser-check', '--disable-background-networking', '--disable-component-update',
                   '--disable-sync', '--disable-default-apps', '--disable-extensions', '--mute-audio',
                   '--disable-features=Translate,MediaRouter,OptimizationHints',
                   '--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1',
                   '--remote-debugging-address=127.0.0.1', '--remote-debugging-port=0',
                   f'--user-data-dir={self.profile.name}', f'--window-size={VIEWPORT[0]},{VIEWPORT[1]}',
                   'about:blank']
        self.process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                        start_new_session=True)
        port_file = Path(self.profile.name) / 'DevToolsActivePort'
        deadline = time.monotonic() + 60.0
        while not (port_file.is_file() and port_file.read_text().strip()):
            if self.process.poll() is not None or time.monotonic() > deadline:
                self.close()
                raise BrowserError(f'{self.executable} did not start (exit code {self.process.returncode})')
            time.sleep(0.1)
        self.port = int(port_file.read_text().split()[0])

    def _http(self, path: str, method: str = 'GET'):
        request = urllib.request.Request(f'http://127.0.0.1:{self.port}{path}', method=method)
        direct = urllib.request.build_opener(urllib.request.ProxyHandler({}))   # never through a proxy
        with direct.open(request, timeout=30) as response:
            body = response.read().decode()
        return json.loads(body) if body.startswith(('{', '[')) else body       # /json/close answers in text

    def load(self, url: str, screenshot: Path | None = None) -> tuple[dict, list, bytes | None]:
        """(page probe, problems from events, screenshot PNG) of ``url`` in a fresh tab."""
        target = self._http('/json/new?' + urllib.parse.quote('about:blank', safe=':'), method='PUT')
        tab = _Tab(target['webSocketDebuggerUrl'])
        try:
            for domain in ('Page', 'Runtime', 'Log', 'Network'):
                tab.send(f'{domain}.enable')
            tab.send('Emulation.setDeviceMetricsOverride', width=VIEWPORT[0], height=VIEWPORT[1],
                     deviceScaleFactor=1, mobile=False)
            tab.send('Page.navigate', url=url)
            problems = [] if tab.wait_for('Page.loadEventFired') else [f'no load event within {LOAD_TIMEOUT_S} s']
            tab.drain(SETTLE_S)
            probe = json.loads(tab.send('Runtime.evaluate', expression=PAGE_PROBE, returnByValue=True)
                               ['result']['value'])
            problems += _event_problems(tab.events)
            png = None
            if screenshot is not None:
                png = base64.b64decode(tab.send('Page.captureScreenshot', format='png')['data'])
            return probe, problems, png
        finally:
            tab.close()
            self._http(f'/json/close/{target["id"]}')

    def close(self):
        # Chromium's helpers (renderers, crash handler) share its session and may still be writing the
        # profile after the main process has gone, so the whole group is stopped and awaited before the
        # profile is removed; otherwise removing it races their last writes (ENOTEMPTY).
        self._signal_group(signal.SIGTERM)
        try:
            self.process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self._signal_group(signal.SIGKILL)
            self.process.wait()
        deadline = time.monotonic() + 10.0
        while self._signal_group(0) and time.monotonic() < deadline:
            time.sleep(0.05)
        self._signal_group(signal.SIGKILL)
        for _ in range(50):
            try:
                self.profile.cleanup()
                return
            except OSError:
                time.sleep(0.1)
        self.profile.cleanup()

    def _signal_group(self, signum: int) -> bool:
        """Send ``signum`` to Chromium's process group; False once no process of it is left."""
        try:
            os.killpg(self.process.pid, signum)
            return True
        except (ProcessLookupError, PermissionError):
            return False

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _event_problems(events) -> list[str]:
    problems = []
    for event in events:
        method, params = event.get('method'), event.get('params', {})
        if method == 'Runtime.consoleAPICalled' and params.get('type') in ('error', 'assert'):
            text = ' '.join(str(a.get('value', a.get('description', ''))) for a in params.get('args', []))
            problems.append(f'console {params["type"]}: {text}')
        elif method == 'Runtime.exceptionThrown':
            details = params.get('exceptionDetails', {})
            problems.append('uncaught exception: ' + details.get('exception', {}).get('description', details.get('text', '')))
        elif method == 'Log.entryAdded' and params.get('entry', {}).get('level') == 'error':
            entry = params['entry']
            if entry.get('url', '').endswith('/favicon.ico'):
                continue                         # asked for by the browser itself, not by the page
            problems.append(f'console error: {entry.get("text", "")} {entry.get("url", "")}'.strip())
    return problems


_ID_PATTERN = re.compile(r'''\b(?:id|name)\s*=\s*["']([^"']+)["']''')


def _ids_of(path: Path, cache: dict) -> set:
    if path not in cache:
        cache[path] = set(_ID_PATTERN.findall(path.read_text(encoding='utf-8', errors='replace')))
    return cache[path]


def _link_problems(page: Path, root: Path, base: str, probe: dict, cache: dict) -> list[str]:
    """Targets inside the served folder that lead nowhere: no such file, or no such anchor on it."""
    problems = []
    for target in sorted(set(probe['targets'])):
        if not target.startswith(base):
            continue                                       # another site, a data: URI, mailto: ...
        parsed = urllib.parse.urlparse(target)
        relative = urllib.parse.unquote(parsed.path[len(urllib.parse.urlparse(base).path):])
        path = root / relative
        if path.is_dir():
            path = path / 'index.html'
        if not path.is_file():
            problems.append(f'link to {relative or "/"}: no such file')
            continue
        if parsed.fragment and path.suffix == '.html':
            anchor = urllib.parse.unquote(parsed.fragment)
            ids = set(probe['ids']) if path == page else _ids_of(path, cache)
            if anchor not in ids:
                problems.append(f'link to {relative}#{anchor}: no such anchor')
    return problems


def check_folder(root: Path, browser: Chromium, screenshots: Path | None = None,
                 pages: list[Path] | None = None) -> list[PageResult]:
    """Load every ``*.html`` under ``root`` (or the given ``pages``) and check it; screenshots into a
    folder named after ``root`` under ``screenshots``."""
    root = Path(root).resolve()
    pages = sorted(root.rglob('*.html')) if pages is None else [Path(p).resolve() for p in pages]
    server = _Server(root)
    cache, results = {}, []
    try:
        for page in pages:
            relative = page.relative_to(root).as_posix()
            url = server.base + urllib.parse.quote(relative)
            shot = None
            if screenshots is not None:
                shot = Path(screenshots) / root.name / (relative.replace('/', '__').removesuffix('.html') + '.png')
            probe, problems, png = browser.load(url, shot)
            problems += [f'image did not load: {src}' for src in probe['broken']]
            problems += _link_problems(page, root, server.base, probe, cache)
            if png is not None:
                shot.parent.mkdir(parents=True, exist_ok=True)
                shot.write_bytes(png)
            results.append(PageResult(url=url, path=page, title=probe['title'], problems=problems, screenshot=shot))
    finally:
        server.close()
    return results


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog='python -m docs_tools.browser_check', description=__doc__.split('\n')[0])
    parser.add_argument('folders', nargs='+', type=Path, metavar='DIR', help='folders whose *.html pages to load')
    parser.add_argument('--screenshots', type=Path, metavar='OUT', help='keep a PNG of each page under OUT')
    args = parser.parse_args(argv)
    missing = [str(f) for f in args.folders if not f.is_dir()]
    if missing:
        print(f'browser_check: no such folder: {missing[0]}', file=sys.stderr)
        return 2
    failed = 0
    with Chromium() as browser:
        for folder in args.folders:
            for result in check_folder(folder, browser, args.screenshots):
                status = 'ok' if result.ok else 'FAILED'
                print(f'{status:6} {result.path.relative_to(Path(folder).resolve())} ({result.title})')
                for problem in result.problems:
                    print(f'       {problem}')
                failed += not result.ok
    print(f'{failed} page(s) failed' if failed else 'every page loaded cleanly')
    return 1 if failed else 0


if __name__ == '__main__':
    sys.exit(main())
