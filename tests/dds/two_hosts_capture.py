#!/usr/bin/env python3
"""two_hosts_capture.py IFACE ADDR_A ADDR_B OUT_JSON [MAX_SECONDS]: counts what crosses IFACE.

Run it inside one of two_hosts.sh's namespaces, on the veth end. It captures with an
AF_PACKET socket (no tcpdump needed), both directions, until SIGTERM (or MAX_SECONDS, default
300, so it never outlives a killed test by long), then writes OUT_JSON:
  packets      every frame seen
  ipv4         IPv4 packets; udp: of them UDP
  unicast_ab   IPv4 packets from one of ADDR_A/ADDR_B to the other
  stray        IPv4 packets that are not (multicast, broadcast, other addresses), by "src>dst"
  arp, other   frames that are not IPv4 (ARP is expected; IPv6 is disabled by the test)
"""
import json
import signal
import socket
import sys
import time

iface, addr_a, addr_b, out = sys.argv[1:5]
pair = {(addr_a, addr_b), (addr_b, addr_a)}
end = time.monotonic() + (float(sys.argv[5]) if len(sys.argv) > 5 else 300.0)
stop = False


def on_term(_sig, _frame):
    global stop
    stop = True


signal.signal(signal.SIGTERM, on_term)
signal.signal(signal.SIGINT, on_term)

s = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.ntohs(0x0003))  # ETH_P_ALL
s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 8 << 20)
s.bind((iface, 0))
s.settimeout(0.1)
n = {"packets": 0, "ipv4": 0, "udp": 0, "unicast_ab": 0, "arp": 0, "other": 0}
stray = {}
with open(out + ".ready", "w"):
    pass
while not stop and time.monotonic() < end:
    try:
        f = s.recv(128)
    except socket.timeout:
        continue
    except InterruptedError:
        continue
    n["packets"] += 1
    ethertype = f[12:14]
    if ethertype == b"\x08\x06":
        n["arp"] += 1
        continue
    if ethertype != b"\x08\x00" or len(f) < 34:
        n["other"] += 1
        continue
    n["ipv4"] += 1
    if f[23] == 17:
        n["udp"] += 1
    src, dst = socket.inet_ntoa(f[26:30]), socket.inet_ntoa(f[30:34])
    if (src, dst) in pair:
        n["unicast_ab"] += 1
    else:
        key = src + ">" + dst
        stray[key] = stray.get(key, 0) + 1
n["stray"] = stray
with open(out, "w") as o:
    json.dump(n, o)
