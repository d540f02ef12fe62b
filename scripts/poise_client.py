#!/usr/bin/env python3
"""A client of `poise --no-gui serve` (docs/serve-protocol.md), standard library only.

As a module:
    with PoiseServer("./build/poise") as poise:
        r = poise.request("validate", scene="scenes/table.json", object="scenes/objects/cube.json",
                          pose=[1.7, 0, 2.93, 0, 0, 0, 1])
        print(r["valid"], r["reasons"])

As a script, it validates every pose of a JSON-lines file (a dataset's placements.jsonl, `plan --count`
output, or [x, y, z, qx, qy, qz, qw] per line) through one server and prints a summary:
    scripts/poise_client.py ./build/poise scenes/table.json scenes/objects/cube.json poses.jsonl
"""
import itertools
import json
import subprocess
import sys
import time


class PoiseError(Exception):
    """The server answered a request with {"error": ...}."""


class PoiseServer:
    """One `poise --no-gui serve` process; requests are answered in order, one line each."""

    def __init__(self, binary="./build/poise", options=(), cwd=None):
        self._process = subprocess.Popen([binary, "--no-gui", "serve", *options], stdin=subprocess.PIPE,
                                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=cwd)
        self._ids = itertools.count(1)

    def request(self, command, **fields):
        """Sends one request and returns its answer; raises PoiseError for an error answer."""
        rid = next(self._ids)
        self._process.stdin.write(json.dumps({"id": rid, "command": command, **fields}) + "\n")
        self._process.stdin.flush()
        line = self._process.stdout.readline()
        if not line:
            raise PoiseError("the server closed its output: " + self._process.stderr.read())
        answer = json.loads(line)
        if answer.get("id") != rid:
            raise PoiseError(f"answer to request {answer.get('id')}, expected {rid}")
        if "error" in answer:
            raise PoiseError(answer["error"])
        return answer

    def close(self):
        """Closes the server's input; returns its exit code and what it wrote to stderr."""
        self._process.stdin.close()
        code = self._process.wait()
        return code, self._process.stderr.read()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def main(argv):
    if len(argv) != 5 or argv[1] in ("-h", "--help"):
        print(__doc__)
        return 0 if len(argv) > 1 and argv[1] in ("-h", "--help") else 2
    binary, scene, obj, poses = argv[1:]
    valid = checked = bad = 0
    start = time.monotonic()
    with open(poses) as f, PoiseServer(binary) as poise:
        for number, line in enumerate(f, 1):
            if not line.strip():
                continue
            row = json.loads(line)
            pose = row["pose"] if isinstance(row, dict) and "pose" in row else row
            if isinstance(pose, dict):
                pose = {"position": pose["position"], "quaternion": pose["quaternion"]}
            try:
                r = poise.request("validate", scene=scene, object=obj, pose=pose)
            except PoiseError as e:
                print(f"{poses}: line {number}: {e}", file=sys.stderr)
                bad += 1
                continue
            checked += 1
            valid += 1 if r["valid"] else 0
    seconds = time.monotonic() - start
    print(f"{valid} of {checked} poses valid, {bad} refused; {checked + bad} requests in {seconds:.2f} s")
    return 0 if bad == 0 else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
