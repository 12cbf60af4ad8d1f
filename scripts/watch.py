#!/usr/bin/python3
"""Watch one run of rollout-server over its WebSocket, the way the viewer does (README tour).

    scripts/watch.py RUN_ID [--server URL] [--channels x,y]
                             [--disturb x=8 --at 0.5] [--token TOKEN]

Prints the channels from `meta`, one line per `frames` batch (the last row of the chosen channels),
every `event`, and the final status with the summary from `end`. With --disturb, sends
{"type":"disturb","set":{...}} once the streamed time reaches --at (a live run only), as in the
TBG paper's disturbance experiment. Runs on Debian's /usr/bin/python3 with python3-websockets (installed by scripts/setup.sh):
a pyenv or venv python3 does not see Debian's packages.
Exit status: 0 when the run succeeded, 1 otherwise.
"""
import argparse
import asyncio
import json
import os
import sys

import websockets


def parse_set(pairs):
    out = {}
    for pair in pairs:
        name, _, value = pair.partition("=")
        out[name] = float(value)
    return out


async def watch(args):
    url = args.server.replace("http", "ws", 1).rstrip("/") + f"/api/runs/{args.run}/stream"
    headers = {"Authorization": f"Bearer {args.token}"} if args.token else None
    disturbance = parse_set(args.disturb)
    async with websockets.connect(url, extra_headers=headers, max_size=None) as ws:
        columns = []
        async for text in ws:
            m = json.loads(text)
            kind = m["type"]
            if kind == "meta":
                names = [c["name"] for c in m["channels"]]
                wanted = args.channels.split(",") if args.channels else names[1:5]
                columns = [(n, names.index(n)) for n in wanted if n in names]
                print(f"{m['run']['scenario']} ({m['run']['mode']}, {m['run']['status']}): "
                      f"channels {', '.join(names)}")
                if disturbance and (m["run"]["mode"] != "live" or m["run"]["status"] not in ("queued", "running")):
                    print("not disturbing: only a queued or running live run can be disturbed")
                    disturbance = None
            elif kind == "frames" and m["rows"]:
                last = m["rows"][-1]
                shown = "  ".join(f"{n}={last[i]:+.5g}" for n, i in columns)
                print(f"t={last[0]:7.3f}  rows {m['first_index']}..{m['first_index'] + len(m['rows']) - 1}  {shown}")
                if disturbance and last[0] >= args.at:
                    try:
                        await ws.send(json.dumps({"type": "disturb", "set": disturbance}))
                    except websockets.ConnectionClosed:
                        print("the run ended before the disturbance could be sent")
                    disturbance = None
            elif kind == "event":
                e = m["event"]
                print(f"event at t={e['t']:.3f}: {e['type']} {e.get('detail', '')}")
            elif kind in ("error", "ack"):
                print(f"{kind}: {json.dumps(m)}")
            elif kind == "dropped":
                print(f"dropped by the server: {m['reason']}")
                return False
            elif kind == "end":
                print(f"end: {m['status']}  summary {json.dumps(m.get('summary'))}")
                return m["status"] == "succeeded"
    return False


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run", help="run id, e.g. r_1715000000000_00a1b2")
    p.add_argument("--server", default=os.environ.get("ROLLOUT_SERVER", "http://127.0.0.1:8080"),
                   help="the server's base URL (default: $ROLLOUT_SERVER or http://127.0.0.1:8080)")
    p.add_argument("--channels", help="comma-separated channel names to print (default: the first four)")
    p.add_argument("--disturb", action="append", default=[], metavar="STATE=VALUE")
    p.add_argument("--at", type=float, default=0.0, help="simulated time of the disturbance [s]")
    p.add_argument("--token", help="bearer token, when the server runs with --token")
    args = p.parse_args()
    sys.exit(0 if asyncio.run(watch(args)) else 1)


if __name__ == "__main__":
    main()
