#!/usr/bin/env bash
# `rotorlab web` tried as a visitor with bad intent would (issue 24): 200 connections from 127.0.0.1
# that each send half a request head and hold it, then a viewer from 127.0.0.2 who must get the
# page at once; a 2 MB header line (431, and the rest of it taken without a reset); and the half-sent heads dropped at the request timeout
# (10 s), after which 127.0.0.1 is served again. No rig is needed. Usage: web_limits.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
src=$2
work=$(mktemp -d /tmp/rotorlab-web-limits.XXXXXX)
"$build/bin/rotorlab" web --domain 69 --loopback --port 0 --port-file "$work/port" > "$work/web.out" 2> "$work/web.err" &
web=$!
trap 'kill -TERM $web 2>/dev/null || true' EXIT
for _ in $(seq 100); do [ -s "$work/port" ] && break; sleep 0.1; done
[ -s "$work/port" ] || { cat "$work/web.err"; echo "FAIL: rotorlab web did not start"; exit 1; }
python3 - "$(cat "$work/port")" <<'PY'
import socket, sys, time
port = int(sys.argv[1])
def connect(src):
    s = socket.socket()
    s.bind((src, 0))
    s.connect(("127.0.0.1", port))
    return s
send_errors = []
def answer(s, request, timeout=5.0):
    s.settimeout(timeout)
    try:
        s.sendall(request)
    except (BrokenPipeError, ConnectionResetError) as e:  # the server closed first: its answer may still be there
        send_errors.append(e)
    data = b""
    try:
        while True:
            chunk = s.recv(65536)
            if not chunk:
                break
            data += chunk
    except (socket.timeout, ConnectionResetError):
        pass
    return data.split(b"\r\n", 1)[0].decode(errors="replace")
problems = []
def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok: problems.append(what)

held = []
for _ in range(200):
    s = connect("127.0.0.1")
    s.sendall(b"GET / HTTP/1.1\r\nHost: 127.0.0.1\r\n")  # never the blank line
    held.append(s)
time.sleep(0.5)
t0 = time.monotonic()
line = answer(connect("127.0.0.2"), b"GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n")
check(line == "HTTP/1.1 200 OK", f"a viewer from 127.0.0.2 beside 200 half-sent heads from 127.0.0.1: {line!r} in {time.monotonic() - t0:.2f} s")
line = answer(connect("127.0.0.2"), b"GET / HTTP/1.1\r\nX-Big: " + b"a" * (2 << 20) + b"\r\n\r\n")
check(line.startswith("HTTP/1.1 431"), f"a 2 MB header line: {line!r}")
check(not send_errors, f"the rest of the 2 MB was taken (lingering close) without a reset: {send_errors!r}")
refused = closed = 0
for s in held:  # all but 16 were answered 503 at once; the 16 are closed at the request timeout
    s.settimeout(30)
    try:
        data = s.recv(4096)
        refused += data.startswith(b"HTTP/1.1 503")
        closed += data == b""
    except ConnectionResetError:
        closed += 1
    except socket.timeout:
        pass
dropped_s = time.monotonic() - t0
per_address = 16  # WebServer::Options::max_per_address, which rotorlab web leaves at its default
check(refused == 200 - per_address, f"{refused} of 200 from one address answered 503 at once")
check(closed == per_address, f"the other {closed} closed by the server {dropped_s:.1f} s after their half head (request timeout 10 s)")
line = answer(connect("127.0.0.1"), b"GET / HTTP/1.1\r\nConnection: close\r\n\r\n")
check(line == "HTTP/1.1 200 OK", f"127.0.0.1 served again: {line!r}")
sys.exit(1 if problems else 0)
PY
