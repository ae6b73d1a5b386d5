#!/usr/bin/env python3
"""rtps_capture.py OUT_JSON [MAX_SECONDS]: counts the RTPS submessages sent over UDP on lo.

Run it inside the benchmark's private network namespace (scripts/netns-run), beside DDS
processes that send over UDP (flockmap's `peers` profile, the floor's `-t udp`): shared memory
cannot be captured. It reads every frame sent on lo with an AF_PACKET socket (no tcpdump; on
lo each frame is seen once), until SIGTERM or MAX_SECONDS (default 600), then writes OUT_JSON:

  packets, bytes        UDP datagrams that hold an RTPS message, and their UDP payload bytes
  user, builtin         submessage counts by kind (data, data_frag, heartbeat, acknack, gap,
                        nack_frag, heartbeat_frag, info_ts, info_dst, other), split by whether
                        the writer's entity is a user one or a builtin one (discovery,
                        liveliness): an entity id whose kind byte has both top bits set is
                        builtin (RTPS 2.3, 9.3.1.2)
  info                  submessages without an entity (info_ts, info_dst, pad, ...)
  dropped               frames the kernel dropped because this reader fell behind (if not 0,
                        the counts are low by about that many packets)
"""
import json
import signal
import socket
import struct
import sys
import time

out = sys.argv[1]
end = time.monotonic() + (float(sys.argv[2]) if len(sys.argv) > 2 else 600.0)
stop = False


def on_term(_sig, _frame):
    global stop
    stop = True


signal.signal(signal.SIGTERM, on_term)
signal.signal(signal.SIGINT, on_term)

KINDS = {0x15: "data", 0x16: "data_frag", 0x07: "heartbeat", 0x06: "acknack", 0x08: "gap",
         0x12: "nack_frag", 0x13: "heartbeat_frag", 0x09: "info_ts", 0x0E: "info_dst"}
# Where the writer's entity id sits in the submessage body (bytes from its start).
WRITER_AT = {0x15: 8, 0x16: 8, 0x07: 4, 0x06: 4, 0x08: 4, 0x12: 4, 0x13: 4}
SOL_PACKET, PACKET_STATISTICS = 263, 6

counts = {"user": {}, "builtin": {}, "info": {}}
packets = 0
payload_bytes = 0


def count(side, kind):
    c = counts[side]
    c[kind] = c.get(kind, 0) + 1


def parse(msg):
    """Counts the submessages of one RTPS message (header already checked)."""
    at = 20  # "RTPS", version, vendor, guid prefix
    while at + 4 <= len(msg):
        sid, flags = msg[at], msg[at + 1]
        (length,) = struct.unpack_from("<H" if flags & 1 else ">H", msg, at + 2)
        body = at + 4
        kind = KINDS.get(sid, "other_%02x" % sid)
        w = WRITER_AT.get(sid)
        side = "info"  # info_ts, info_dst, pad...: no entity of their own
        if w is not None and body + w + 4 <= len(msg):
            side = "builtin" if (msg[body + w + 3] & 0xC0) == 0xC0 else "user"
        count(side, kind)
        if length == 0 and sid not in (0x01, 0x0C):  # the last one runs to the end
            break
        at = body + length


s = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.ntohs(0x0800))  # ETH_P_IP
# SO_RCVBUF is capped at net.core.rmem_max; as root, force it (the processes measured keep the
# CPUs busy, and this reader must not fall behind).
try:
    s.setsockopt(socket.SOL_SOCKET, 33, 256 << 20)  # SO_RCVBUFFORCE
except PermissionError:
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 256 << 20)
s.bind(("lo", 0))
s.settimeout(0.1)
with open(out + ".ready", "w"):
    pass
while not stop and time.monotonic() < end:
    try:
        frame, addr = s.recvfrom(65535)
    except socket.timeout:
        continue
    if len(frame) < 14 + 20 + 8 + 20:
        continue
    ip = frame[14:]
    if ip[9] != 17:  # UDP
        continue
    ihl = (ip[0] & 0x0F) * 4
    udp = ip[ihl:]
    msg = udp[8:]
    if msg[:4] != b"RTPS":
        continue
    packets += 1
    payload_bytes += len(msg)
    parse(msg)
stats = s.getsockopt(SOL_PACKET, PACKET_STATISTICS, 8)
_, dropped = struct.unpack("II", stats)
with open(out, "w") as f:
    json.dump({"packets": packets, "bytes": payload_bytes, "user": counts["user"],
               "builtin": counts["builtin"], "info": counts["info"], "dropped": dropped}, f)
