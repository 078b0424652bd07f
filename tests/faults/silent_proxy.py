#!/usr/bin/env python3
"""A UDP link that goes silent mid-upload: forwards datagrams between a ground station (sending to
our port) and a vehicle at 127.0.0.1:--to-port until the vehicle has sent --requests item requests
(MISSION_REQUEST_INT 51 or MISSION_REQUEST 40), then drops everything, both ways, heartbeats too.
Stops after --max-run-s. Prints what it passed on stderr."""
import argparse
import os
import select
import socket
import sys
import time

p = argparse.ArgumentParser()
p.add_argument("--to-port", type=int, required=True)
p.add_argument("--port-file", required=True)
p.add_argument("--requests", type=int, default=3)
p.add_argument("--max-run-s", type=float, default=30)
a = p.parse_args()
gcs_side = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
gcs_side.bind(("127.0.0.1", 0))
veh_side = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
veh_side.bind(("127.0.0.1", 0))
with open(a.port_file + ".tmp", "w") as f:
    f.write(f"{gcs_side.getsockname()[1]}\n")
os.rename(a.port_file + ".tmp", a.port_file)
gcs, requests, silent_since, passed, dropped = None, 0, None, 0, 0
end = time.monotonic() + a.max_run_s
while time.monotonic() < end:
    r, _, _ = select.select([gcs_side, veh_side], [], [], 0.05)
    for s in r:
        data, addr = s.recvfrom(65536)
        if silent_since is not None:
            dropped += 1
            continue
        if s is gcs_side:
            gcs = addr
            veh_side.sendto(data, ("127.0.0.1", a.to_port))
        elif gcs is not None:
            msgid = int.from_bytes(data[7:10], "little") if data[:1] == b"\xfd" and len(data) > 10 else -1
            gcs_side.sendto(data, gcs)
            if msgid in (40, 51):
                requests += 1
                if requests >= a.requests:
                    silent_since = time.monotonic()
                    print(f"silent_proxy: silent after {requests} item requests", file=sys.stderr, flush=True)
        passed += 1
print(f"silent_proxy: passed {passed}, dropped {dropped}", file=sys.stderr)
