#!/usr/bin/env python3
"""two_hosts_capture.py [--pcap FILE] [--datagrams FILE] IFACE ADDR_A ADDR_B OUT_JSON [MAX_SECONDS]:
counts what crosses IFACE, and with --pcap/--datagrams keeps its bytes.

Run it inside one of two_hosts.sh's namespaces, on the veth end. It captures with an
AF_PACKET socket (no tcpdump needed), both directions, until SIGTERM (or MAX_SECONDS, default
300, so it never outlives a killed test by long), then writes OUT_JSON:
  packets      every frame seen
  ipv4         IPv4 packets; udp: of them UDP
  unicast_ab   IPv4 packets from one of ADDR_A/ADDR_B to the other
  udp_ab, udp_ba  UDP packets (or fragments of UDP datagrams) from ADDR_A to ADDR_B, and back
  stray        IPv4 packets that are not (multicast, broadcast, other addresses), by "src>dst"
  arp, other   frames that are not IPv4 (ARP is expected; IPv6 is disabled by the test)
  dropped      frames the kernel dropped because this capture fell behind (PACKET_STATISTICS)
  datagrams    with --datagrams: UDP datagrams written (reassembled from their IP fragments)
--pcap FILE: every frame, whole, in pcap format (Ethernet; readable by tcpdump or Wireshark).
--datagrams FILE: the payload of every UDP datagram between ADDR_A and ADDR_B, its IP
fragments joined (a value split across two frames is whole here), one after the other.
(tests/dds/secure_veth.sh searches both for the map's doubles.)
"""
import json
import signal
import socket
import struct
import sys
import time

args = sys.argv[1:]
keep = {"--pcap": None, "--datagrams": None}
while args and args[0] in keep and len(args) > 1:
    keep[args[0]] = open(args[1], "wb")
    args = args[2:]
iface, addr_a, addr_b, out = args[0:4]
pair = {(addr_a, addr_b), (addr_b, addr_a)}
end = time.monotonic() + (float(args[4]) if len(args) > 4 else 300.0)
pcap, datagrams = keep["--pcap"], keep["--datagrams"]
SNAPLEN = 262144
if pcap:  # pcap global header: microsecond timestamps, version 2.4, Ethernet
    pcap.write(struct.pack("<IHHiIII", 0xA1B2C3D4, 2, 4, 0, 0, SNAPLEN, 1))
stop = False


def on_term(_sig, _frame):
    global stop
    stop = True


signal.signal(signal.SIGTERM, on_term)
signal.signal(signal.SIGINT, on_term)

s = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.ntohs(0x0003))  # ETH_P_ALL
try:  # room for bursts while this loop falls behind (as root, beyond net.core.rmem_max)
    s.setsockopt(socket.SOL_SOCKET, 33, 64 << 20)  # SO_RCVBUFFORCE
except OSError:
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 8 << 20)
s.bind((iface, 0))
s.settimeout(0.1)
n = {"packets": 0, "ipv4": 0, "udp": 0, "unicast_ab": 0, "udp_ab": 0, "udp_ba": 0, "arp": 0,
     "other": 0, "datagrams": 0}
stray = {}
fragments = {}  # (src, dst, id) -> {offset: bytes}, and the total length once the last came


def keep_datagram(f, ihl, src, dst):
    """With --datagrams: the UDP payload of this IPv4 packet, once its datagram is whole."""
    flags_offset = struct.unpack("!H", f[20:22])[0]
    more, offset = flags_offset & 0x2000, (flags_offset & 0x1FFF) * 8
    total = struct.unpack("!H", f[16:18])[0]
    body = f[14 + ihl:14 + total]
    if not more and offset == 0:
        whole = body
    else:
        key = (src, dst, f[18:20])
        parts = fragments.setdefault(key, {})
        parts[offset] = body
        if not more:
            parts["end"] = offset + len(body)
        if "end" not in parts:
            return
        whole, at = b"", 0
        while at in parts:
            whole += parts[at]
            at += len(parts[at])
        if at != parts["end"]:
            return
        del fragments[key]
    datagrams.write(whole[8:])  # past the UDP header
    n["datagrams"] += 1


with open(out + ".ready", "w"):
    pass
while not stop and time.monotonic() < end:
    try:
        f = s.recv(SNAPLEN if pcap or datagrams else 128)
    except socket.timeout:
        continue
    except InterruptedError:
        continue
    n["packets"] += 1
    if pcap:
        t = time.time()
        pcap.write(struct.pack("<IIII", int(t), int(t % 1 * 1e6), len(f), len(f)) + f)
    ethertype = f[12:14]
    if ethertype == b"\x08\x06":
        n["arp"] += 1
        continue
    if ethertype != b"\x08\x00" or len(f) < 34:
        n["other"] += 1
        continue
    n["ipv4"] += 1
    udp = f[23] == 17
    if udp:
        n["udp"] += 1
    src, dst = socket.inet_ntoa(f[26:30]), socket.inet_ntoa(f[30:34])
    if (src, dst) in pair:
        n["unicast_ab"] += 1
        if udp:
            n["udp_ab" if src == addr_a else "udp_ba"] += 1
            if datagrams:
                keep_datagram(f, (f[14] & 0x0F) * 4, src, dst)
    else:
        key = src + ">" + dst
        stray[key] = stray.get(key, 0) + 1
n["stray"] = stray
# struct tpacket_stats {tp_packets, tp_drops} (SOL_PACKET 263, PACKET_STATISTICS 6)
n["dropped"] = struct.unpack("II", s.getsockopt(263, 6, 8))[1]
for f in (pcap, datagrams):
    if f:
        f.close()
with open(out, "w") as o:
    json.dump(n, o)
