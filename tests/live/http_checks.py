#!/usr/bin/env python3
"""Checks the live view's HTTP answers, good and bad, against a running monitor.

usage: http_checks.py HOST PORT [TOKEN]

With TOKEN (the live view's --http-token-file), every request carries it (?token=) but those
that show a missing or wrong one refused; the Host header checks run either way.

Prints one "ok"/"FAIL" line per check and exits with the number of failures.
"""
import json
import re
import socket
import sys
import time
import urllib.error
import urllib.parse
import urllib.request

host, port = sys.argv[1], int(sys.argv[2])
token = sys.argv[3] if len(sys.argv) > 3 else ""
base = f"http://{host}:{port}"
hostport = f"{host}:{port}"
failures = 0


def check(what, ok, detail=""):
    global failures
    print(f"{'ok  ' if ok else 'FAIL'} {what}" + (f" ({detail})" if detail else ""))
    failures += 0 if ok else 1


def tokened(path):
    """The path with the token as a query parameter (if there is a token)."""
    if not token:
        return path
    return path + ("&" if "?" in path else "?") + "token=" + urllib.parse.quote(token)


def request(method, path, body=None, headers=None, with_token=True):
    """(status, headers, body) of one request; 4xx/5xx are answers too."""
    url = base + (tokened(path) if with_token else path)
    req = urllib.request.Request(url, data=body, method=method, headers=headers or {})
    try:
        with urllib.request.urlopen(req, timeout=10) as r:
            return r.status, r.headers, r.read()
    except urllib.error.HTTPError as e:
        return e.code, e.headers, e.read()


def raw(data, read_timeout=5.0):
    """Sends raw bytes, returns the status line of the answer ('' if the server just closed)."""
    with socket.create_connection((host, port), timeout=read_timeout) as s:
        s.sendall(data)
        got = b""
        try:
            while b"\r\n" not in got:
                chunk = s.recv(4096)
                if not chunk:
                    break
                got += chunk
        except socket.timeout:
            return "(no answer)"
    return got.split(b"\r\n", 1)[0].decode("latin-1")


def status_of(line):
    m = re.match(r"HTTP/1\.[01] (\d{3})", line)
    return int(m.group(1)) if m else 0


# The good requests.
status, headers, body = request("GET", "/snapshot")
check("GET /snapshot: 200 application/json", status == 200 and
      headers.get("Content-Type", "").startswith("application/json"), f"{status} {headers.get('Content-Type')}")
snap = json.loads(body)
g = snap["grid"]
check("the snapshot has the grid, one estimate per cell and every agent",
      len(snap["estimate"]) == g["nx"] * g["ny"] == snap["cells"] and len(snap["agents"]) > 0,
      f"nx={g['nx']} ny={g['ny']} cells={snap['cells']} agents={len(snap['agents'])}")
check("unknown cells are null, known ones numbers",
      sum(v is not None for v in snap["estimate"]) == snap["known"], f"known={snap['known']}")
time.sleep(1.0)
later = json.loads(request("GET", "/snapshot")[2])
check("/snapshot: the step increases", later["step"] > snap["step"], f"{snap['step']} -> {later['step']}")

status, headers, page = request("GET", "/")
text = page.decode("utf-8", "replace")
check("GET /: 200 text/html", status == 200 and headers.get("Content-Type", "").startswith("text/html"),
      f"{status} {len(page)} bytes")
external = re.findall(r"""(?:src|href)\s*=\s*["']?(?:https?:)?//[^"'\s>]*""", text, re.I)
external += re.findall(r"""url\(\s*["']?(?:https?:)?//""", text, re.I)
external += re.findall(r"""@import""", text, re.I)
check("the page loads nothing from elsewhere", not external, ", ".join(external[:3]))
check("the page's policy forbids anything but itself", "default-src 'none'" in
      headers.get("Content-Security-Policy", ""), headers.get("Content-Security-Policy", ""))

with socket.create_connection((host, port), timeout=5) as s:
    s.sendall(f"GET {tokened('/events')} HTTP/1.1\r\nHost: {hostport}\r\nAccept: text/event-stream\r\n\r\n".encode())
    got = b""
    deadline = time.time() + 5
    while len(re.findall(rb"data: \{.*?\}\n", got)) < 1 and time.time() < deadline:
        chunk = s.recv(65536)
        if not chunk:
            break
        got += chunk
head = got.split(b"\r\n\r\n", 1)[0].decode("latin-1")
check("GET /events: 200 text/event-stream", head.startswith("HTTP/1.1 200") and
      "text/event-stream" in head, head.splitlines()[0] if head else "nothing")
events = re.findall(rb"data: (\{.*?\})\n", got)
try:
    first = json.loads(events[0])
    check("an event is the JSON snapshot", "step" in first and "estimate" in first, f"step {first['step']}")
except (IndexError, ValueError) as e:
    check("an event is the JSON snapshot", False, str(e))

# Only the names it is bound to (no DNS rebinding), and only with its token.
def plain(status_body):
    return status_body[2].decode("utf-8", "replace").strip().replace("\n", " / ")


for name in (f"localhost:{port}", f"LocalHost:{port}", hostport):
    status = request("GET", "/snapshot", headers={"Host": name})[0]
    check(f"Host {name}: 200", status == 200, str(status))
for name in (f"rebound.example:{port}", f"{host}.nip.io:{port}", f"{host}:{port + 1}", host,
             f"localhost.rebound.example:{port}"):
    answer = request("GET", "/snapshot", headers={"Host": name})
    check(f"Host {name}: 403, saying which names it answers", answer[0] == 403 and
          "answers only the Host names" in plain(answer), f"{answer[0]}: {plain(answer)}")
answer = request("GET", "/", headers={"Host": f"rebound.example:{port}"})
check("the page, for Host rebound.example: 403 and no page", answer[0] == 403 and
      b"<html" not in answer[2].lower(), str(answer[0]))
line = raw(b"GET " + tokened("/snapshot").encode() + b" HTTP/1.0\r\n\r\n")
check("no Host header at all: 403", status_of(line) == 403, line)
if token:
    answer = request("GET", "/snapshot", with_token=False)
    check("no token: 401, saying that it needs one", answer[0] == 401 and "needs its token" in
          plain(answer), f"{answer[0]}: {plain(answer)}")
    for path in ("/", "/events"):
        status = request("GET", path, with_token=False)[0]
        check(f"no token, {path}: 401", status == 401, str(status))
    answer = request("GET", "/snapshot?token=" + urllib.parse.quote(token + "x"), with_token=False)
    check("a wrong token: 401, saying it is wrong", answer[0] == 401 and "wrong token" in
          plain(answer), f"{answer[0]}: {plain(answer)}")
    status = request("GET", "/snapshot?token=" + urllib.parse.quote(token[:-1]), with_token=False)[0]
    check("the token less its last character: 401", status == 401, str(status))
    status = request("GET", "/snapshot", headers={"Authorization": "Bearer wrong"},
                     with_token=False)[0]
    check("a wrong token in an Authorization header: 401", status == 401, str(status))
    status = request("GET", "/snapshot", headers={"Authorization": "Bearer " + token},
                     with_token=False)[0]
    check("the token in an Authorization header: 200", status == 200, str(status))
    status, _, page = request("GET", "/")
    check("the page with ?token=: 200, and it passes the token on", status == 200 and
          b"withToken(\"events\")" in page, str(status))
    answer = request("GET", "/snapshot", headers={"Host": f"rebound.example:{port}"})
    check("the right token for the wrong Host: 403 all the same", answer[0] == 403, str(answer[0]))

# The bad ones: each a 4xx answer, never a crash.
status = request("GET", "/no/such/page")[0]
check("unknown path: 404", status == 404, str(status))
status = request("GET", "/snapshot/../../etc/passwd")[0]
check("path outside the pages: 4xx", 400 <= status < 500, str(status))
status, headers, _ = request("POST", "/", b"a=1", {"Content-Type": "application/x-www-form-urlencoded"})
check("POST /: 405 with Allow", status == 405 and "GET" in headers.get("Allow", ""), f"{status} Allow={headers.get('Allow')}")
status = request("PUT", "/snapshot", b"{}")[0]
check("PUT /snapshot: 405", status == 405, str(status))
status = request("DELETE", "/events")[0]
check("DELETE /events: 405", status == 405, str(status))
status = request("POST", "/nowhere", b"x")[0]
check("POST to an unknown path: 404", status == 404, str(status))
line = raw(b"GET /" + b"a" * 20000 + b" HTTP/1.1\r\nHost: x\r\n\r\n")
check("a 20 kB request line: 4xx", 400 <= status_of(line) < 500, line)
line = raw(b"GET " + tokened("/").encode() + b" HTTP/1.1\r\nHost: " + hostport.encode() + b"\r\nX-Big: " + b"b" * 20000 + b"\r\n\r\n")
check("a 20 kB header: 4xx", 400 <= status_of(line) < 500, line)
line = raw(b"GET " + tokened("/").encode() + b" HTTP/1.1\r\nHost: " + hostport.encode() + b"\r\n" + b"".join(b"X-%d: y\r\n" % i for i in range(2000)) + b"\r\n")
check("2000 headers: 4xx", 400 <= status_of(line) < 500 or line == "", line or "closed")
line = raw(b"GET " + tokened("/snapshot").encode() + b" HTTP/1.1\r\nHost: " + hostport.encode() + b"\r\nContent-Length: 10000000\r\n\r\n" + b"z" * 1000)
check("GET with a 10 MB body announced: 413", status_of(line) == 413, line)
line = raw(b"POST " + tokened("/").encode() + b" HTTP/1.1\r\nHost: " + hostport.encode() + b"\r\nContent-Length: 10000000\r\n\r\n" + b"z" * 1000)
check("POST with a 10 MB body announced: 4xx", 400 <= status_of(line) < 500, line)
line = raw(b"GARBAGE\r\n\r\n")
check("a malformed request line: 400", status_of(line) == 400, line)
line = raw(b"GET / HTTP/9.9\r\n\r\n")
check("an unknown HTTP version: 4xx", 400 <= status_of(line) < 500, line)
line = raw(bytes(range(256)) * 4 + b"\r\n\r\n")
check("binary junk: 4xx or closed", line == "" or 400 <= status_of(line) < 500, line or "closed")
line = raw(b"GET " + tokened("/").encode() + b" HTTP/1.1\r\nHost: " + hostport.encode() + b"\r\nContent-Length: -5\r\n\r\n")
check("a negative Content-Length: 4xx", 400 <= status_of(line) < 500, line)
# A client that sends half a request and stops, while others are served.
lazy = socket.create_connection((host, port), timeout=5)
lazy.sendall(b"GET " + tokened("/snapshot").encode() + b" HTTP/1.1\r\nHost: " + hostport.encode() + b"\r\n")
status = request("GET", "/snapshot")[0]
check("served while another client stalls mid-request", status == 200, str(status))
lazy.close()
# Many event streams at once: the extra ones are turned away, the snapshot still answers.
streams = []
for _ in range(12):
    s = socket.create_connection((host, port), timeout=5)
    s.sendall(f"GET {tokened('/events')} HTTP/1.1\r\nHost: {hostport}\r\n\r\n".encode())
    streams.append(s)
codes = []
for s in streams:
    try:
        codes.append(status_of(s.recv(4096).split(b"\r\n", 1)[0].decode("latin-1")))
    except socket.timeout:
        codes.append(0)
check("12 event streams at once: some served, the rest 503", codes.count(200) >= 1 and
      all(c in (200, 503) for c in codes), " ".join(map(str, codes)))
status = request("GET", "/snapshot")[0]
check("/snapshot answers with the streams open", status == 200, str(status))
for s in streams:
    s.close()
time.sleep(0.5)
status = status_of(raw(b"GET " + tokened("/events").encode() + b" HTTP/1.1\r\nHost: " + hostport.encode() + b"\r\n\r\n"))
check("a stream can be opened again once they are closed", status == 200, str(status))

sys.exit(failures)
