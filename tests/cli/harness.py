"""What the CLI test scripts of this folder share: a work folder made fresh, and check(), which
prints each assertion as ok/FAIL on stderr and keeps the failures in `fails` (a script ends
with sys.exit(1 if fails else 0))."""
import os
import shutil
import sys

fails = []


def check(cond, msg):
    print(("ok:   " if cond else "FAIL: ") + msg, file=sys.stderr)
    if not cond:
        fails.append(msg)


def fresh_dir(path):
    shutil.rmtree(path, ignore_errors=True)
    os.makedirs(path)
