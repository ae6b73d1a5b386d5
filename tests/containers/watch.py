"""watch.py OUT DOMAIN SECONDS: until SECONDS have passed or OUT.stop exists, looks every 50 ms
at every flockmap process of the compose run (a flockmap-* executable started with --domain
DOMAIN and --scenario /scenarios/...) and writes OUT (JSON): for each process seen, its command,
network and IPC namespaces, and whether it mapped anything in /dev/shm."""
import json, os, sys, time

out, domain, seconds = sys.argv[1], sys.argv[2], float(sys.argv[3])
seen = {}
end = time.time() + seconds
while time.time() < end and not os.path.exists(out + ".stop"):
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            if not os.path.basename(os.readlink(f"/proc/{pid}/exe")).startswith("flockmap-"):
                continue
            argv = open(f"/proc/{pid}/cmdline", "rb").read().decode().split("\0")
            if "--domain" not in argv or argv[argv.index("--domain") + 1] != domain:
                continue
            if not any(a.startswith("/scenarios/") for a in argv):
                continue
            p = seen.setdefault(pid, {"argv": " ".join(argv[:3]), "shm": False})
            p["net"] = os.readlink(f"/proc/{pid}/ns/net")
            p["ipc"] = os.readlink(f"/proc/{pid}/ns/ipc")
            if " /dev/shm/" in open(f"/proc/{pid}/maps").read():
                p["shm"] = True
        except (OSError, IndexError):
            continue  # not ours, or it has just exited
    time.sleep(0.05)
json.dump(seen, open(out, "w"), indent=1)
