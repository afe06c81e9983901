"""What the DDS CLI tests share: a failure ends the test with "FAIL: ...", a check that holds
prints "ok: ..." (CTest matches both)."""
import sys


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def check(cond, msg):
    if not cond:
        fail(msg)
    print("ok: " + msg)
