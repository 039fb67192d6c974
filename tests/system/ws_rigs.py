#!/usr/bin/env python3
"""Connect to `rotorlab web` at HOST PORT as a WebSocket client (RFC 6455, by hand: the standard
library has none) and print the rigs whose `status` messages arrive within SECONDS, once at least
two have; exit 1 with what was seen otherwise. Used by tests/system/lab_pc.sh."""
import base64
import json
import os
import socket
import struct
import sys
import time

host, port, seconds = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
deadline = time.monotonic() + seconds
sock = None
while sock is None:
    try:
        sock = socket.create_connection((host, port), timeout=2)
    except OSError as e:  # the station may still be starting
        if time.monotonic() > deadline:
            print(f"cannot connect: {e}")
            sys.exit(1)
        time.sleep(0.2)
key = base64.b64encode(os.urandom(16)).decode()
sock.sendall((f"GET /ws HTTP/1.1\r\nHost: {host}:{port}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
              f"Sec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n\r\n").encode())
buf = b""
while b"\r\n\r\n" not in buf:
    chunk = sock.recv(4096)
    if not chunk:
        print("closed during the handshake")
        sys.exit(1)
    buf += chunk
head, buf = buf.split(b"\r\n\r\n", 1)
if b" 101 " not in head.split(b"\r\n")[0]:
    print("handshake refused: " + head.split(b"\r\n")[0].decode())
    sys.exit(1)


def frame():
    """One server frame (servers do not mask): (opcode, payload), or None when the time is up."""
    global buf
    while True:
        if len(buf) >= 2:
            length, offset = buf[1] & 0x7F, 2
            if length == 126:
                length, offset = (struct.unpack(">H", buf[2:4])[0], 4) if len(buf) >= 4 else (None, 0)
            elif length == 127:
                length, offset = (struct.unpack(">Q", buf[2:10])[0], 10) if len(buf) >= 10 else (None, 0)
            if length is not None and len(buf) >= offset + length:
                opcode, payload, buf = buf[0] & 0x0F, buf[offset:offset + length], buf[offset + length:]
                return opcode, payload
        if time.monotonic() > deadline:
            return None
        sock.settimeout(max(0.05, deadline - time.monotonic()))
        try:
            chunk = sock.recv(65536)
        except socket.timeout:
            return None
        if not chunk:
            return None
        buf += chunk


rigs = set()
while len(rigs) < 2:
    f = frame()
    if f is None:
        break
    opcode, payload = f
    if opcode != 1:
        continue
    message = json.loads(payload)
    if message.get("type") == "status":
        rigs.add(message["status"]["rig"])
print(" ".join(sorted(rigs)))
sys.exit(0 if len(rigs) >= 2 else 1)
