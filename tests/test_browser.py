"""The built course pages in a real browser: headless Chromium over the DevTools protocol.

For every page of the built book (``_build/html``, and the student build
``_build/student/_build/html`` when it exists) it asserts that

- every TeX formula rendered: each Sphinx math element holds a MathJax container,
  no MathJax error, and no raw ``\\(``, ``\\[``, ``$$`` or ``$\\cmd ...$`` is left
  in the text (code blocks excepted);
- nothing is loaded from another host (scripts, stylesheets, fonts, images): every
  request the page makes is to a local file (links such as Binder/Colab are fine);
- no console error, no uncaught exception, no failed load;
- every image (and video/animation source) is present and decodes;
- every internal link resolves: its file exists and its #fragment is an id there;
- no widget view is left for a CDN to fill (the explorer shows its PNG);
- nothing is cut off: at 1280x800 and at 390x844, no formula, code cell, output, table or
  image is wider than its container without a scroll bar of its own; and a screenshot
  of every page at both widths is saved under ``_build/screenshots/<edition>/``.

Run after the book is built (``make test`` does). Chromium is looked for as
``chromium`` (or $ROBODYN_CHROMIUM); when it is missing and ROBODYN_INSTALL_CHROMIUM=1
(``make test`` sets it) it is installed with apt-get if we are root, else the
tests are skipped with a message that says why. The checker itself is tested on
small hand-made pages, so we know it can fail.
"""

from __future__ import annotations

import base64
import html.parser
import json
import os
import queue
import shutil
import subprocess
import tempfile
import threading
import time
from pathlib import Path
from urllib.parse import unquote, urlsplit

import pytest

ROOT = Path(__file__).resolve().parent.parent
BUILDS = {"book": ROOT / "_build" / "html",
          "student": ROOT / "_build" / "student" / "_build" / "html"}
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--remote-debugging-pipe"]
LOCAL_SCHEMES = {"file", "data", "blob", "about"}


# ---------------------------------------------------------------------------------
# Finding (or installing) Chromium

def _find_chromium():
    chosen = os.environ.get("ROBODYN_CHROMIUM")
    for name in [chosen] if chosen else ["chromium", "chromium-browser"]:
        if shutil.which(name):
            return shutil.which(name)
    return None


def chromium_or_reason():
    """(path, None) when Chromium is usable, else (None, why not)."""
    exe = _find_chromium()
    if exe:
        return exe, None
    if os.environ.get("ROBODYN_CHROMIUM"):
        return None, f"ROBODYN_CHROMIUM={os.environ['ROBODYN_CHROMIUM']} is not a program"
    if os.environ.get("ROBODYN_INSTALL_CHROMIUM") != "1":
        return None, ("chromium is not installed (make test installs it with apt-get "
                      "when run as root; or apt-get install chromium)")
    if not shutil.which("apt-get") or os.geteuid() != 0:
        return None, ("chromium is not installed and cannot be installed here "
                      "(needs apt-get and root): apt-get install chromium")
    for cmd in (["apt-get", "update", "-qq"],
                ["apt-get", "install", "-y", "-qq", "--no-install-recommends", "chromium"]):
        done = subprocess.run(cmd, capture_output=True, text=True,
                              env={**os.environ, "DEBIAN_FRONTEND": "noninteractive"})
        if done.returncode != 0:
            return None, f"installing chromium failed ({' '.join(cmd)}): {done.stderr[-300:]}"
    exe = _find_chromium()
    return (exe, None) if exe else (None, "apt-get installed chromium but it is not on PATH")


# Runs in the page after its load event: resolves once MathJax (if any) has typeset.
_SETTLE = ("(async () => { for (let i = 0; i < 100 && window.MathJax"
           " && !(MathJax.startup && MathJax.startup.promise); i++)"
           " await new Promise(r => setTimeout(r, 50));"
           " if (window.MathJax && MathJax.startup) await MathJax.startup.promise;"
           " await new Promise(r => setTimeout(r, 300)); })()")


# ---------------------------------------------------------------------------------
# A minimal DevTools-protocol client over --remote-debugging-pipe (standard library)

class Browser:
    """Headless Chromium driven over its DevTools pipe (fd 3 in, fd 4 out)."""

    def __init__(self, exe):
        self.profile = tempfile.mkdtemp(prefix="robodyn-chromium-")
        to_chrome_r, self._to_chrome = os.pipe()
        self._from_chrome, from_chrome_w = os.pipe()

        def wire():  # in the child: the pipe ends become fds 3 and 4
            os.dup2(to_chrome_r, 3)
            os.dup2(from_chrome_w, 4)

        self.proc = subprocess.Popen(
            [exe, *FLAGS, f"--user-data-dir={self.profile}", "about:blank"],
            preexec_fn=wire, pass_fds=(3, 4), stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL)
        os.close(to_chrome_r)
        os.close(from_chrome_w)
        self._next_id = 0
        self._replies: dict[int, dict] = {}
        self.events: queue.Queue = queue.Queue()
        self._lock = threading.Condition()
        threading.Thread(target=self._read, daemon=True).start()
        target = self.call("Target.createTarget", url="about:blank")["targetId"]
        self.session = self.call("Target.attachToTarget", targetId=target,
                                 flatten=True)["sessionId"]
        for domain in ("Page", "Runtime", "Log", "Network"):
            self.call(f"{domain}.enable", session=True)

    def _read(self):
        buffer = b""
        while True:
            chunk = os.read(self._from_chrome, 1 << 16)
            if not chunk:
                with self._lock:
                    self._lock.notify_all()
                return
            buffer += chunk
            *messages, buffer = buffer.split(b"\0")
            for raw in messages:
                message = json.loads(raw)
                if "id" in message:
                    with self._lock:
                        self._replies[message["id"]] = message
                        self._lock.notify_all()
                else:
                    self.events.put(message)

    def call(self, method, session=False, timeout=30, **params):
        with self._lock:
            self._next_id += 1
            number = self._next_id
        message = {"id": number, "method": method, "params": params}
        if session:
            message["sessionId"] = self.session
        os.write(self._to_chrome, json.dumps(message).encode() + b"\0")
        deadline = time.monotonic() + timeout
        with self._lock:
            while number not in self._replies:
                left = deadline - time.monotonic()
                if left <= 0 or self.proc.poll() is not None:
                    raise RuntimeError(f"Chromium did not answer {method}")
                self._lock.wait(left)
            reply = self._replies.pop(number)
        if "error" in reply:
            raise RuntimeError(f"{method}: {reply['error']}")
        return reply.get("result", {})

    def evaluate(self, expression, timeout=30):
        result = self.call("Runtime.evaluate", session=True, timeout=timeout,
                           expression=expression, awaitPromise=True, returnByValue=True)
        if "exceptionDetails" in result:
            raise RuntimeError(f"page script failed: {result['exceptionDetails']}")
        return result["result"].get("value")

    def drain(self):
        out = []
        while True:
            try:
                out.append(self.events.get_nowait())
            except queue.Empty:
                return out

    def open(self, url, timeout=30):
        """Load url; return the protocol events seen until it and its math have settled."""
        self.drain()
        self.call("Page.navigate", session=True, url=url)
        return self.settle(timeout)

    def settle(self, timeout=30):
        """Wait for the load event and for MathJax; return the events seen meanwhile.

        A page that moves on by itself (index.html redirects to the intro) is
        followed: the checks then apply to where it lands.
        """
        events, deadline = [], time.monotonic() + timeout
        for _ in range(3):  # the page itself, and up to two redirects
            while time.monotonic() < deadline:
                try:
                    event = self.events.get(timeout=max(0.01, deadline - time.monotonic()))
                except queue.Empty:
                    break
                events.append(event)
                if event.get("method") == "Page.loadEventFired":
                    break
            try:  # MathJax typesets after the load event; wait for it (and late scripts)
                self.evaluate(_SETTLE)
                break
            except RuntimeError as exc:
                if "navigated" not in str(exc):
                    raise
        return events + self.drain()

    def inspect(self, events):
        """Run the DOM checks in the page (following a late redirect); adds to events."""
        for attempt in range(3):
            try:
                return self.evaluate(_INSPECT)
            except RuntimeError as exc:
                if "navigated" not in str(exc) or attempt == 2:
                    raise
                events += self.settle()

    def screenshot(self, url, path, width=1200, height=1600):
        self.call("Emulation.setDeviceMetricsOverride", session=True, width=width,
                  height=height, deviceScaleFactor=1, mobile=False)
        self.open(url)
        data = self.call("Page.captureScreenshot", session=True, format="png")["data"]
        Path(path).write_bytes(base64.b64decode(data))

    def close(self):
        try:
            self.call("Browser.close", timeout=5)
        except RuntimeError:
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        os.close(self._to_chrome)
        shutil.rmtree(self.profile, ignore_errors=True)


# ---------------------------------------------------------------------------------
# The page checker

# Runs in the page: what the DOM says after scripts and MathJax have run.
_INSPECT = r"""(() => {
  const math = [...document.querySelectorAll('.math')];
  const unrendered = math.filter(e => !e.querySelector('mjx-container'))
                         .map(e => e.textContent.trim().slice(0, 60));
  const merrors = [...document.querySelectorAll('mjx-merror')]
                         .map(e => e.textContent.slice(0, 60));
  const body = document.body.cloneNode(true);
  body.querySelectorAll('pre, code, script, style, textarea, mjx-container, .highlight')
      .forEach(e => e.remove());
  const text = body.textContent;
  const raw = ['\\(', '\\)', '\\[', '\\]', '$$'].filter(s => text.includes(s))
      .map(s => s + ' in "' + text.slice(Math.max(0, text.indexOf(s) - 30),
                                         text.indexOf(s) + 40).replace(/\s+/g, ' ') + '"');
  const dollar = text.match(/\$[^$\n]{0,200}?(\\[A-Za-z]+|[_^])[^$\n]{0,200}?\$/);
  if (dollar) raw.push('$...$ in "' + dollar[0].slice(0, 70) + '"');
  const images = [...document.images].map(i => ({src: i.currentSrc || i.src,
      ok: i.complete && i.naturalWidth > 0, alt: i.getAttribute('alt') || ''}));
  const media = [...document.querySelectorAll('video[src], source[src], audio[src], '
      + 'iframe[src], embed[src], object[data]')].map(e => e.src || e.data);
  const links = [...document.querySelectorAll('a[href]')].map(a => a.href);
  const ids = [...document.querySelectorAll('[id], a[name]')].map(e => e.id || e.name);
  const widgets = document.querySelectorAll(
      'script[type="application/vnd.jupyter.widget-view+json"], .jupyter-widgets').length;
  return {mathCount: math.length, mjx: document.querySelectorAll('mjx-container').length,
          unrendered, merrors, raw, images, media, links, ids, widgets};
})()"""


# Runs in the page: the elements wider than their place with no scroll bar of their own.
_OVERFLOW = r"""(() => {
  const column = document.querySelector('article.bd-article') || document.querySelector('main')
      || document.body;
  const edge = Math.min(column.getBoundingClientRect().right, window.innerWidth) + 1;
  const scrolls = e => ['auto', 'scroll'].includes(getComputedStyle(e).overflowX);
  const held = e => {  // inside something that scrolls and itself stays in the column
    for (let a = e.parentElement; a && a !== document.body; a = a.parentElement)
      if (scrolls(a) && a.getBoundingClientRect().right <= edge) return true;
    return false;
  };
  const what = e => e.tagName.toLowerCase() + (e.className && typeof e.className === 'string'
      ? '.' + e.className.trim().split(/\s+/)[0] : '') + ' "'
      + (e.textContent || e.getAttribute('alt') || '').replace(/\s+/g, ' ').trim().slice(0, 50)
      + '"';
  const out = [];
  const items = column.querySelectorAll('mjx-container[display="true"], div.math, '
      + 'pre, div.cell_output, div.output, table, img, '
      + 'video, iframe');
  for (const e of items) {
    const r = e.getBoundingClientRect();
    if (r.width === 0 || r.height === 0) continue;  // folded away (a closed solution)
    const spills = e.scrollWidth > e.clientWidth + 1 && !scrolls(e)
        && getComputedStyle(e).overflowX !== 'hidden';
    const sticksOut = r.right > edge && !held(e);
    if ((spills && !held(e)) || sticksOut)
      out.push(what(e) + ' is ' + Math.round(Math.max(e.scrollWidth, r.width)) + ' px wide, '
               + 'its place ' + Math.round(Math.min(e.clientWidth, edge - r.left)) + ' px');
  }
  return out;
})()"""

WIDTHS = {"wide": (1280, 800, False), "narrow": (390, 844, True)}
SHOTS = ROOT / "_build" / "screenshots"


def overflowing(browser, page: Path, width, height, mobile, shot=None) -> list[str]:
    """Open a page at a viewport size; return what is cut off (and save a screenshot of
    the whole page to `shot`)."""
    browser.call("Emulation.setDeviceMetricsOverride", session=True, width=width,
                 height=height, deviceScaleFactor=1, mobile=mobile)
    browser.open(page.resolve().as_uri())
    found = browser.evaluate(_OVERFLOW)
    if shot is not None:
        # the whole page at once, in a viewport as tall as the page: laid out as a reader
        # sees it (a capture beyond the viewport lays a tall page out anew, and the
        # notation page then came out shifted sideways, its left part missing)
        tall = min(browser.evaluate("document.documentElement.scrollHeight"), 30000)
        browser.call("Emulation.setDeviceMetricsOverride", session=True, width=width,
                     height=tall, deviceScaleFactor=1, mobile=mobile)
        browser.evaluate(_SETTLE)  # the resize may typeset the math anew
        tall = min(browser.evaluate("document.documentElement.scrollHeight"), 30000)
        data = browser.call("Page.captureScreenshot", session=True, format="png",
                            clip={"x": 0, "y": 0, "width": width, "height": tall,
                                  "scale": 1})["data"]
        shot.parent.mkdir(parents=True, exist_ok=True)
        shot.write_bytes(base64.b64decode(data))
    browser.call("Emulation.clearDeviceMetricsOverride", session=True)
    return found


class _Ids(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.ids = set()

    def handle_starttag(self, tag, attrs):
        for key, value in attrs:
            if key == "id" or (tag == "a" and key == "name"):
                self.ids.add(value)


_ID_CACHE: dict[Path, set] = {}


def _ids_of(path: Path) -> set:
    if path not in _ID_CACHE:
        parser = _Ids()
        parser.feed(path.read_text(encoding="utf-8", errors="replace"))
        _ID_CACHE[path] = parser.ids
    return _ID_CACHE[path]


def _local_path(url):
    parts = urlsplit(url)
    return Path(unquote(parts.path)), unquote(parts.fragment)


def check_page(browser, page: Path) -> list[str]:
    """Open one page; return its problems as sentences (empty: the page is fine)."""
    url = page.resolve().as_uri()
    events = browser.open(url)
    dom = browser.inspect(events)
    problems = []
    requested = {}
    for event in events:
        method, params = event.get("method"), event.get("params", {})
        if method == "Network.requestWillBeSent":
            request_url = params["request"]["url"]
            requested[params["requestId"]] = request_url
            if urlsplit(request_url).scheme not in LOCAL_SCHEMES:
                problems.append(f"loads from another host: {request_url}")
        elif method == "Network.loadingFailed" and not params.get("canceled"):
            problems.append(f"failed to load {requested.get(params['requestId'], '?')}: "
                            f"{params.get('errorText')}")
        elif method == "Runtime.exceptionThrown":
            details = params["exceptionDetails"]
            text = details.get("exception", {}).get("description") or details.get("text")
            problems.append(f"uncaught exception: {text}")
        elif method == "Runtime.consoleAPICalled" and params.get("type") in ("error", "assert"):
            text = " ".join(str(a.get("value", a.get("description", "")))
                            for a in params.get("args", []))
            problems.append(f"console error: {text}")
        elif method == "Log.entryAdded" and params["entry"].get("level") == "error":
            problems.append(f"console error: {params['entry'].get('text')} "
                            f"{params['entry'].get('url', '')}".strip())
    if dom["mathCount"] and dom["mjx"] == 0:
        problems.append(f"MathJax rendered none of the {dom['mathCount']} formulas")
    problems += [f"formula not rendered: {text!r}" for text in dom["unrendered"]]
    problems += [f"MathJax error in a formula: {text!r}" for text in dom["merrors"]]
    problems += [f"raw TeX left in the text: {text}" for text in dom["raw"]]
    problems += [f"image missing or broken: {img['src'][:120]}" for img in dom["images"]
                 if not img["ok"]]
    # alt text that says what a figure shows: not empty, not the image's own file name
    problems += [f"image without alt text: {img['src'][-60:]} (alt {img['alt'][:40]!r})"
                 for img in dom["images"] if img["ok"] and (
                     len(img["alt"].strip()) < 4 or img["alt"].strip().lower().endswith(
                         (".png", ".svg", ".gif", ".jpg", ".jpeg")))]
    for src in dom["media"]:
        scheme = urlsplit(src).scheme
        if scheme == "file" and not _local_path(src)[0].exists():
            problems.append(f"animation/media file missing: {src}")
        elif scheme not in LOCAL_SCHEMES:
            problems.append(f"media from another host: {src}")
    if dom["widgets"]:
        problems.append(f"{dom['widgets']} widget view(s) with no static picture")
    own_ids = set(dom["ids"])
    for link in dict.fromkeys(dom["links"]):
        parts = urlsplit(link)
        if parts.scheme != "file":
            continue  # external links (Binder, Colab, the repository) are links, not loads
        target, fragment = _local_path(link)
        if target.is_dir():
            target = target / "index.html"
        if not target.exists():
            problems.append(f"broken link: {link}")
        elif fragment and target.suffix == ".html":
            ids = own_ids if target == page.resolve() else _ids_of(target)
            if fragment not in ids:
                problems.append(f"broken link: no #{fragment} in {target.name}")
    return problems


def pages_of(build: Path) -> list[Path]:
    skip = {"_static", "_sources", "_images"}
    return sorted(p for p in build.rglob("*.html")
                  if not skip & set(p.relative_to(build).parts))


# ---------------------------------------------------------------------------------
# Fixtures and tests

@pytest.fixture(scope="module")
def browser():
    exe, reason = chromium_or_reason()
    if exe is None:
        pytest.skip(f"browser test skipped: {reason}")
    b = Browser(exe)
    yield b
    b.close()


def test_without_chromium_the_reason_is_clear(monkeypatch):
    monkeypatch.delenv("ROBODYN_CHROMIUM", raising=False)
    monkeypatch.setattr(shutil, "which", lambda name: None)
    monkeypatch.setenv("ROBODYN_INSTALL_CHROMIUM", "1")
    monkeypatch.setattr(os, "geteuid", lambda: 1000)
    exe, reason = chromium_or_reason()
    assert exe is None and "cannot be installed here (needs apt-get and root)" in reason
    monkeypatch.delenv("ROBODYN_INSTALL_CHROMIUM")
    assert "chromium is not installed" in chromium_or_reason()[1]
    monkeypatch.setenv("ROBODYN_CHROMIUM", "/nonexistent/chrome")
    assert "is not a program" in chromium_or_reason()[1]


PNG = base64.b64decode("iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mP8"
                       "z8DwHwAFBQIAX8jx0gAAAABJRU5ErkJggg==")


def _page(tmp_path, body, name="page.html"):
    (tmp_path / "dot.png").write_bytes(PNG)
    (tmp_path / "other.html").write_text('<html><body><p id="there">x</p></body></html>')
    path = tmp_path / name
    path.write_text(f"<!DOCTYPE html><html><head><meta charset='utf-8'></head>"
                    f"<body>{body}</body></html>", encoding="utf-8")
    return path


GOOD = ('<h1 id="top">Fine</h1><img src="dot.png" alt="a dot"><a href="other.html#there">ok</a>'
        '<a href="#top">up</a><a href="https://mybinder.org/v2/gh/x/y">Binder is a link</a>'
        '<pre>code may say $$ and \\(</pre>')


def test_checker_passes_a_good_page(browser, tmp_path):
    assert check_page(browser, _page(tmp_path, GOOD)) == []


@pytest.mark.parametrize("bad, expected", [
    ('<a href="missing.html">x</a>', "broken link"),
    ('<a href="other.html#nowhere">x</a>', "broken link: no #nowhere"),
    ('<a href="#nowhere">x</a>', "broken link: no #nowhere"),
    ("<p>the energy $$E = T + V$$ in raw TeX</p>", "raw TeX"),
    ("<p>the angle $\\theta_1$ in raw TeX</p>", "raw TeX left in the text: $...$"),
    ('<span class="math">\\(x^2\\)</span>', "formula not rendered"),
    ('<img src="missing.png">', "image missing"),
    ('<img src="dot.png" alt="../_images/dot.png">', "image without alt text"),
    ('<img src="dot.png">', "image without alt text"),
    ("<script>console.error('boom')</script>", "console error: boom"),
    ("<script>undefinedFunction()</script>", "uncaught exception"),
    ('<script src="https://cdn.example.invalid/widgets.js"></script>', "another host"),
    ('<link rel="stylesheet" href="https://fonts.example.invalid/f.css">', "another host"),
    ('<img src="https://img.example.invalid/a.png">', "another host"),
    ('<video src="missing.mp4"></video>', "media file missing"),
    ('<script type="application/vnd.jupyter.widget-view+json">{}</script>', "widget view"),
])
def test_checker_catches_a_bad_page(browser, tmp_path, bad, expected):
    problems = check_page(browser, _page(tmp_path, GOOD + bad))
    assert any(expected in p for p in problems), problems


def _build_or_skip(kind):
    build = BUILDS[kind]
    if not (build / "index.html").exists():
        pytest.skip(f"no {kind} build in {build} (make book / make book-student first)")
    return build


@pytest.mark.parametrize("kind", ["book", "student"])
def test_every_page_works_in_the_browser(browser, kind):
    build = _build_or_skip(kind)
    pages = pages_of(build)
    assert len(pages) >= 5, pages
    problems = {str(p.relative_to(build)): check_page(browser, p) for p in pages}
    problems = {page: found for page, found in problems.items() if found}
    assert not problems, json.dumps(problems, indent=1, ensure_ascii=False)


def test_the_overflow_check_catches_what_is_cut_off(browser, tmp_path):
    wide = "<pre style='overflow: visible'>" + "x = 1 + " * 60 + "</pre>"
    page = _page(tmp_path, "<main style='max-width: 600px'>" + wide + "</main>")
    found = overflowing(browser, page, 1280, 800, False)
    assert found and "pre" in found[0] and "px wide" in found[0], found
    fine = "<pre style='overflow-x: auto'>" + "x = 1 + " * 60 + "</pre>"
    page = _page(tmp_path, "<main style='max-width: 600px'>" + fine + "</main>", "fine.html")
    assert overflowing(browser, page, 1280, 800, False) == []
    wide_img = "<main style='max-width: 300px'><img src='dot.png' width='900'></main>"
    assert overflowing(browser, _page(tmp_path, wide_img, "img.html"), 390, 844, True)


@pytest.mark.parametrize("width", sorted(WIDTHS))
@pytest.mark.parametrize("kind", ["book", "student"])
def test_nothing_is_cut_off_and_every_page_has_a_screenshot(browser, kind, width):
    build = _build_or_skip(kind)
    problems = {}
    for page in pages_of(build):
        name = str(page.relative_to(build).with_suffix("")).replace("/", "_")
        shot = SHOTS / kind / f"{name}-{width}.png"
        found = overflowing(browser, page, *WIDTHS[width], shot=shot)
        if found:
            problems[str(page.relative_to(build))] = found[:5]
        assert shot.stat().st_size > 1000, shot
    assert not problems, json.dumps(problems, indent=1, ensure_ascii=False)


def _student_has_launch_buttons():
    """Whether the student edition was built with STUDENT_REPO (and so with buttons)."""
    config = ROOT / "_build" / "student-src" / "_config.yml"
    return config.exists() and "binderhub_url:" in config.read_text(encoding="utf-8")


@pytest.mark.parametrize("kind", ["book", "student"])
def test_lecture_pages_have_math_figures_and_exercises(browser, kind):
    build = _build_or_skip(kind)
    for page in sorted((build / "lectures").glob("*.html")):
        browser.open(page.resolve().as_uri())
        found = browser.evaluate("""(() => ({
            mjx: document.querySelectorAll('mjx-container').length,
            images: document.images.length,
            eqno: document.querySelectorAll('.eqno').length,
            exercises: (document.body.innerText.match(/Exercise \\d+\\.\\d+/g) || []).length,
            toggles: [...document.querySelectorAll('details.hide summary')]
                         .map(s => s.innerText.trim()),
            folded: [...document.querySelectorAll('details.hide')].filter(d => !d.open).length,
            download: !!document.querySelector('a[href$=".ipynb"]'),
            binder: !!document.querySelector('a[href^="https://mybinder.org/"]'),
            colab: !!document.querySelector('a[href^="https://colab.research.google.com/"]'),
            repository: !!document.querySelector('a[href^="https://github.com/robodyn-course/"]'),
            placeholders: (document.body.innerText.match(/NOT_ATTEMPTED/g) || []).length,
            widgetCells: [...document.querySelectorAll('div.cell')]
                .filter(c => /widgets\\.explore/.test(c.querySelector('.cell_input')?.textContent))
                .map(c => !!c.querySelector('.cell_output img')),
        }))()""")
        name = page.name
        assert found["mjx"] > 10 and found["images"] >= 1 and found["eqno"] >= 1, (name, found)
        assert found["exercises"] >= 2, (name, found)
        assert found["download"], (name, found)
        if kind == "book" or _student_has_launch_buttons():
            assert found["binder"] and found["colab"], (name, found)
        else:  # built without STUDENT_REPO: no button may open the instructor's repository
            assert not found["binder"] and not found["colab"], (name, found)
            assert not found["repository"], (name, found)
        assert all(found["widgetCells"]), f"{name}: a widget cell without its static figure"
        if kind == "book":  # every solution folded behind "Show solution"
            assert found["toggles"] and set(found["toggles"]) == {"Show solution"}, found
            assert found["folded"] == len(found["toggles"]), found
            assert found["placeholders"] == 0, found
        else:  # solutions left out: placeholders instead, nothing to unfold
            assert found["toggles"] == [] and found["placeholders"] >= 2, (name, found)
