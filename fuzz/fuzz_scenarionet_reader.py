#!/usr/bin/python3
"""Mutation fuzzing of networks/scenarionet_reader.py (libFuzzer cannot drive Python code here).

Takes seed pickles, applies random byte flips, insertions, deletions, truncations and splices,
and runs the reader's `dump` on each in-process, as `lidarad import scenarionet` would. The
contract under test: every input either loads or is refused with the reader's one-line error
(exit status 2); never another exception (a traceback, exit 1), never code from the file. A
finding is written to OUT/finding-N.pkl with its traceback.

Usage: fuzz_scenarionet_reader.py SECONDS OUT SEED.pkl...
"""

import io
import os
import random
import sys
import time
import traceback

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "networks"))
import scenarionet_reader as reader  # noqa: E402

GENERIC = (TypeError, ValueError, KeyError, AttributeError, IndexError, OverflowError)


def mutate(rng, data, seeds):
    b = bytearray(data)
    for _ in range(rng.randint(1, 8)):
        kind = rng.randrange(6)
        if not b:
            b = bytearray(rng.choice(seeds))
        pos = rng.randrange(len(b))
        if kind == 0:
            b[pos] ^= 1 << rng.randrange(8)
        elif kind == 1:
            b[pos] = rng.randrange(256)
        elif kind == 2:
            del b[pos:pos + rng.randint(1, 64)]
        elif kind == 3:
            b[pos:pos] = bytes(rng.randrange(256) for _ in range(rng.randint(1, 16)))
        elif kind == 4:
            b = b[:pos]
        else:
            other = rng.choice(seeds)
            start = rng.randrange(len(other))
            b[pos:pos] = other[start:start + rng.randint(1, 256)]
    return bytes(b)


def main(argv):
    seconds, out = float(argv[1]), argv[2]
    seeds = [open(p, "rb").read() for p in argv[3:]]
    os.makedirs(out, exist_ok=True)
    rng = random.Random(14)
    path = os.path.join(out, "input.pkl")
    dump_path = os.path.join(out, "out.json")
    counts = {"loaded": 0, "refused": 0, "findings": 0}
    t_end = time.time() + seconds
    while time.time() < t_end:
        data = mutate(rng, rng.choice(seeds), seeds)
        with open(path, "wb") as f:
            f.write(data)
        try:
            reader.dump(path, dump_path, 3.5)
            counts["loaded"] += 1
        except reader.ReaderError:
            counts["refused"] += 1
        except GENERIC:
            counts["refused"] += 1  # main() turns these into "not a ScenarioNet scenario (...)"
        except Exception:  # noqa: BLE001 - anything else is a finding
            n = counts["findings"]
            counts["findings"] += 1
            with open(os.path.join(out, "finding-%d.pkl" % n), "wb") as f:
                f.write(data)
            with open(os.path.join(out, "finding-%d.txt" % n), "w") as f:
                f.write(traceback.format_exc())
    total = counts["loaded"] + counts["refused"] + counts["findings"]
    print("scenarionet_reader: %d executions in %.0f s (%d loaded, %d refused, %d findings)"
          % (total, seconds, counts["loaded"], counts["refused"], counts["findings"]))


if __name__ == "__main__":
    main(sys.argv)
