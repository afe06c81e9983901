#!/usr/bin/python3
"""The run's log (--log-level, tasc/loop/log.hpp) on stderr and to the journal.

usage: log_test.py TASC WORK_DIR            the level filtering on stderr
       log_test.py --journal TASC WORK_DIR  the journal path (a fake journald, see below)

The journal cannot be reached in a container without systemd: no journald listens on
/run/systemd/journal/socket. The journal test therefore runs in a private mount namespace
(unshare -m, needs root) with a tmpfs over /run and its own datagram socket at that path,
which receives what sd-journal sends. Nothing of the machine's /run is touched. Without the
rights for that it says so loudly and exits 77 (CTest: skipped, not passed).
"""
import os
import re
import socket
import subprocess
import sys

failures = []


def check(cond, what):
    print(("ok:   " if cond else "FAIL: ") + what)
    if not cond:
        failures.append(what)


def run(args, **kw):
    p = subprocess.run(args, capture_output=True, text=True, timeout=120, **kw)
    print("$", " ".join(args), f"-> {p.returncode}")
    print(p.stderr, end="")
    return p


def levels(tasc, work):
    short = ["run", "--fast", "--seconds", "0.2", "--no-plots", "--out", os.path.join(work, "run")]
    debug_line = "tasc: debug: tasc "
    for where, args in [("before the command", [tasc, "--log-level", "debug"] + short),
                        ("on run", [tasc] + short + ["--log-level", "debug"])]:
        p = run(args)
        check(p.returncode in (0, 1), f"--log-level debug {where}: the run runs")
        check(debug_line in p.stderr and "log level debug, to stderr" in p.stderr,
              f"--log-level debug {where}: the debug line on stderr")
        check("progress: t" in p.stderr, f"--log-level debug {where}: progress lines")
    p = run([tasc] + short)
    check(debug_line not in p.stderr and "progress: t" in p.stderr, "default (info): progress, no debug line")
    for level in ["warn", "error"]:
        p = run([tasc, "--log-level", level] + short)
        check(p.returncode in (0, 1) and "progress: t" not in p.stderr and p.stderr.strip() == "",
              f"--log-level {level}: nothing on stderr for a run without warnings")
        check(re.search(r"^tasc \d+\.\d+\.\d+ \(git [0-9a-f]+(-dirty)?|unknown\)$", p.stdout, re.M) is not None
              and "outputs within tolerance" not in p.stdout, f"--log-level {level}: the summary on stdout as always")
    # An error of the run (its output folder cannot be made) is an error at every level.
    bad = ["run", "--fast", "--seconds", "0.05", "--no-plots", "--out", "/proc/tasc-log-test/out"]
    p = run([tasc, "--log-level", "error"] + bad)
    check(p.returncode == 1 and "tasc: error: " in p.stderr, "--log-level error: the run's error on stderr")
    for value in ["bogus", "", "WARN", "warning"]:
        p = run([tasc, "--log-level", value] + short)
        check(p.returncode != 0 and f"--log-level: must be one of error, warn, info, debug, got '{value}'" in p.stderr,
              f"--log-level '{value}' is refused, naming the value")


def journal_inside(tasc, work):
    """In the private mount namespace: /run is a fresh tmpfs."""
    subprocess.run(["mount", "-t", "tmpfs", "tasc-log-test", "/run"], check=True)
    os.makedirs("/run/systemd/journal")
    sock = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
    sock.bind("/run/systemd/journal/socket")
    sock.settimeout(0)

    def received():
        entries = []
        while True:
            try:
                data = sock.recv(1 << 16)
            except BlockingIOError:
                return entries
            entry = {}
            for line in data.decode().split("\n"):
                if "=" in line:
                    k, v = line.split("=", 1)
                    entry[k] = v
            entries.append(entry)

    def run_with_stream(args, stream=None):
        err_path = os.path.join(work, "stderr.txt")
        with open(err_path, "w") as err:
            st = os.fstat(err.fileno())
            env = dict(os.environ, JOURNAL_STREAM=stream or f"{st.st_dev}:{st.st_ino}")
            p = subprocess.run(args, stdout=subprocess.PIPE, stderr=err, text=True, timeout=120, env=env)
        with open(err_path) as f:
            stderr = f.read()
        print("$", " ".join(args), f"-> {p.returncode}; stderr:\n{stderr}", end="")
        return p, stderr

    # The debug line and an error of the run go to the journal, with their priorities.
    args = [tasc, "--log-level", "debug", "run", "--fast", "--seconds", "0.05", "--no-plots",
            "--out", "/proc/tasc-log-test/out"]
    p, stderr = run_with_stream(args)
    entries = received()
    print("journal entries:", entries)
    check(p.returncode == 1, "the run with an unwritable output folder fails")
    debug = [e for e in entries if e.get("PRIORITY") == "7"]
    error = [e for e in entries if e.get("PRIORITY") == "3"]
    check(len(debug) == 1 and "log level debug, to the journal" in debug[0].get("MESSAGE", ""),
          "the debug line in the journal at priority 7")
    check(len(error) == 1 and "cannot create directories" in error[0].get("MESSAGE", ""),
          "the run's error in the journal at priority 3")
    check(all(e.get("SYSLOG_IDENTIFIER") == "tasc" for e in entries), "SYSLOG_IDENTIFIER=tasc")
    check("tasc: error:" not in stderr and "tasc: debug:" not in stderr,
          "what went to the journal is not also on stderr")
    check("progress: t" in stderr, "progress lines stay on stderr (the journal's stream)")

    # --log-level warn: the debug line is not sent at all.
    p, stderr = run_with_stream([tasc, "--log-level", "warn"] + args[3:])
    entries = received()
    check([e.get("PRIORITY") for e in entries] == ["3"], "--log-level warn: only the error in the journal")

    # JOURNAL_STREAM that is not stderr (another stream, or garbage): stderr as usual.
    for stream in ["1:2", "nonsense", "12:34:56"]:
        p, stderr = run_with_stream(args, stream)
        check(received() == [] and "tasc: debug: " in stderr and "tasc: error: " in stderr,
              f"JOURNAL_STREAM={stream!r} (not stderr): the log on stderr")

    # No journald (its socket is not there): the log stays on stderr.
    sock.close()
    os.unlink("/run/systemd/journal/socket")
    p, stderr = run_with_stream(args)
    check("tasc: debug: " in stderr and "tasc: error: " in stderr, "no journald socket: the log on stderr")


def main():
    if sys.argv[1] == "--journal-inside":
        journal_inside(sys.argv[2], sys.argv[3])
    elif sys.argv[1] == "--journal":
        tasc, work = sys.argv[2], sys.argv[3]
        os.makedirs(work, exist_ok=True)
        probe = subprocess.run(["unshare", "-m", "--propagation", "private", "true"], capture_output=True, text=True)
        if os.geteuid() != 0 or probe.returncode != 0:
            print("#" * 78)
            print("### THE JOURNAL PATH IS NOT TESTED HERE: this test needs root and unshare -m")
            print("### (a private mount namespace for a fake journald socket); got:", probe.stderr.strip())
            print("#" * 78)
            sys.exit(77)
        p = subprocess.run(["unshare", "-m", "--propagation", "private", sys.executable, __file__,
                            "--journal-inside", tasc, work], timeout=300)
        sys.exit(p.returncode)
    else:
        tasc, work = sys.argv[1], sys.argv[2]
        os.makedirs(work, exist_ok=True)
        levels(tasc, work)
    print("log_test:", "FAILED: " + "; ".join(failures) if failures else "ok")
    sys.exit(1 if failures else 0)


main()
