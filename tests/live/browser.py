#!/usr/bin/env python3
"""Opens the live view in headless Chromium through chromedriver (W3C WebDriver over plain
HTTP, no client library) and reads what the page shows at two moments.

usage: browser.py DRIVER_URL PAGE_URL OUT_DIR MIN_STEP GAP_SECONDS

Starts the browser at once (it is the heaviest part: the caller starts the swarm once
OUT_DIR/ready exists), waits until PAGE_URL/snapshot answers with a step past 0, opens the
page, waits until its step counter reaches MIN_STEP, reads the counters (#step, #known,
#total, the status and the agents' list), saves OUT_DIR/live-1.png, waits GAP_SECONDS, reads
again and saves OUT_DIR/live-2.png. Prints one JSON object: {"first": {...}, "second": {...},
"resources": [...], "errors": [...]}. Exit status 1 if the browser cannot be driven.
"""
import base64
import json
import os
import sys
import time
import urllib.parse
import urllib.request

# The flags every Chromium we start gets (the project's rules for a browser on this machine),
# and a profile of its own.
CHROMIUM_FLAGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--disable-extensions", "--disable-default-apps", "--no-default-browser-check",
    "--password-store=basic", "--mute-audio", "--hide-scrollbars",
    "--force-device-scale-factor=1", "--window-size=1600,1000",
]

READ_PAGE = """
const t = (id) => { const e = document.getElementById(id); return e ? e.textContent : null; };
const rows = [...document.querySelectorAll("#agents [data-state]")].map((r) => r.dataset.state);
return {step: t('step'), known: t('known'), total: t('total'), status: t('status-text'),
        rmse: t('rmse'), coverage: t('coverage'), agents: rows, title: document.title};
"""

RESOURCES = """
return performance.getEntriesByType('resource').map((e) => e.name)
  .concat([...document.querySelectorAll('[src],[href]')].map((e) => e.getAttribute('src') || e.getAttribute('href')));
"""


class Driver:
    def __init__(self, base):
        self.base = base.rstrip("/")
        self.session = None

    def call(self, method, path, body=None, timeout=30):
        data = None if body is None else json.dumps(body).encode()
        req = urllib.request.Request(self.base + path, data=data, method=method,
                                     headers={"Content-Type": "application/json"})
        try:
            with urllib.request.urlopen(req, timeout=timeout) as r:
                return json.loads(r.read() or b"null")["value"]
        except urllib.error.HTTPError as e:
            raise RuntimeError(f"{method} {path}: {e.code} {e.read()[:300]!r}") from None

    def start(self, profile):
        caps = {"capabilities": {"alwaysMatch": {
            "browserName": "chrome",
            "goog:chromeOptions": {"binary": "/usr/bin/chromium",
                                   "args": CHROMIUM_FLAGS + [f"--user-data-dir={profile}"]},
        }}}
        self.session = self.call("POST", "/session", caps, timeout=60)["sessionId"]

    def s(self, path):
        return f"/session/{self.session}{path}"

    def run(self, script):
        return self.call("POST", self.s("/execute/sync"), {"script": script, "args": []})

    def screenshot(self, path):
        png = base64.b64decode(self.call("GET", self.s("/screenshot")))
        with open(path, "wb") as f:
            f.write(png)

    def quit(self):
        if self.session:
            try:
                self.call("DELETE", self.s(""), timeout=15)
            except Exception:  # the browser is killed with its process group anyway
                pass


def server_step(page_url):
    # The snapshot beside the page, with the page's query (its token, if any).
    parts = urllib.parse.urlsplit(page_url)
    url = urllib.parse.urlunsplit(parts._replace(path="/snapshot"))
    try:
        with urllib.request.urlopen(url, timeout=2) as r:
            return json.loads(r.read())["step"]
    except Exception:  # not up yet
        return -1


def as_int(text):
    try:
        return int(text)
    except (TypeError, ValueError):
        return -1


def main():
    driver_url, page_url, out_dir, min_step, gap = sys.argv[1:6]
    min_step, gap = int(min_step), float(gap)
    d = Driver(driver_url)
    deadline = time.time() + 30
    while True:  # chromedriver starting
        try:
            if d.call("GET", "/status", timeout=2).get("ready"):
                break
        except Exception:
            pass
        if time.time() > deadline:
            print("chromedriver did not become ready", file=sys.stderr)
            return 1
        time.sleep(0.2)
    try:
        d.start(os.path.join(out_dir, "profile"))
        open(os.path.join(out_dir, "ready"), "w").close()
        deadline = time.time() + 90
        while not server_step(page_url) > 0:
            if time.time() > deadline:
                raise RuntimeError("the live view did not answer within 90 s")
            time.sleep(0.2)
        d.call("POST", d.s("/url"), {"url": page_url})
        deadline = time.time() + 90
        while True:
            first = d.run(READ_PAGE)
            if as_int(first["step"]) >= min_step or time.time() > deadline:
                break
            time.sleep(0.2)
        first["at"] = time.time()
        d.screenshot(os.path.join(out_dir, "live-1.png"))
        time.sleep(gap)
        second = d.run(READ_PAGE)
        second["at"] = time.time()
        d.screenshot(os.path.join(out_dir, "live-2.png"))
        resources = d.run(RESOURCES)
        errors = []
        try:  # chromedriver's own log endpoint; not every version has it
            errors = [e["message"] for e in d.call("POST", d.s("/se/log"), {"type": "browser"})
                      if e.get("level") == "SEVERE"]
        except Exception:
            pass
        print(json.dumps({"first": first, "second": second, "resources": resources,
                          "errors": errors}))
        return 0
    except Exception as e:  # noqa: BLE001 - report whatever broke the session
        print(f"browser: {e}", file=sys.stderr)
        return 1
    finally:
        d.quit()


if __name__ == "__main__":
    sys.exit(main())
