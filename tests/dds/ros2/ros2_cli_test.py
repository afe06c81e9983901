#!/usr/bin/python3
"""A real `tasc run --dds` and a subscriber that knows only ROS 2's definitions
(tasc-ros2-subscriber: sensor_msgs/JointState from a hand-written IDL, tasc_msgs/State from the IDL
of State.msg; no type information, plain CDR), configured the way docs/ros2.md tells a ROS 2 node:
its CYCLONEDDS_URI is taken from docs/ros2.md itself (the first `export CYCLONEDDS_URI='...'`).

usage: ros2_cli_test.py TASC SUBSCRIBER DOCS_ROS2_MD DOMAIN WORKDIR CASE
Each case on its own domain id and a namespace of this process (rt/test<pid>/tasc/...).
"""
import json
import os
import re
import signal
import subprocess
import sys
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from dds_test_util import check, fail  # noqa: E402

TASC, SUB, DOC, DOMAIN, WORK, CASE = sys.argv[1:7]
NS = "test%d/tasc" % os.getpid()
os.makedirs(WORK, exist_ok=True)


def doc_uri():
    with open(DOC) as f:
        m = re.search(r"^export CYCLONEDDS_URI='([^']+)'$", f.read(), re.M)
    if not m:
        fail("%s has no line export CYCLONEDDS_URI='...'" % DOC)
    return m.group(1)


ENV = dict(os.environ, CYCLONEDDS_URI=doc_uri())


def start_run(tag, seconds):
    # tasc itself ignores CYCLONEDDS_URI (its configuration is explicit): the built-in one here.
    cmd = [TASC, "run", "--dds", "--no-plots", "--json", "--seconds", str(seconds), "--out",
           os.path.join(WORK, tag), "--domain", DOMAIN, "--namespace", NS]
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def finish_run(p, codes):
    """The run's JSON summary and stderr; its exit status one of `codes` (0 converged, 1 not
    converged yet: not what these cases judge; 4 stopped by a signal)."""
    out, err = p.communicate(timeout=120)
    if p.returncode not in codes or not out.strip():
        fail("tasc run exited %d; stderr: %s" % (p.returncode, err))
    return json.loads(out), err


def subscriber(kind, topic, qos, count, *extra):
    return [SUB, "--type", kind, "--topic", "rt/%s/%s" % (NS, topic), "--qos", qos, "--domain", DOMAIN,
            "--count", str(count), "--timeout", "60"] + list(extra)


def receive(kind, topic, qos, count, writer_type):
    """The subscriber gets `count` consistent samples from a running tasc."""
    run = start_run("run", 20)
    sub = subprocess.run(subscriber(kind, topic, qos, count), capture_output=True, text=True, timeout=90, env=ENV)
    run.send_signal(signal.SIGINT)  # done: a controlled stop (the run's summary follows)
    finish_run(run, (4,))
    print(sub.stdout.strip())
    lines = sub.stdout.splitlines()
    check(sub.returncode == 0, "the subscriber received %d consistent samples (exit %d, stderr %s)"
          % (count, sub.returncode, sub.stderr.strip()))
    check(any(l == "matched: writer type %s, reliable, volatile" % writer_type for l in lines),
          "the writer it matched is %s, reliable, volatile" % writer_type)
    return lines


def joint_states_default_qos():
    lines = receive("joint_state", "joint_states", "default", 1000, "sensor_msgs::msg::dds_::JointState_")
    check(any("9 names 'arm.q1' .. 'cart.psi_r', 9 positions" in l for l in lines),
          "JointState carries RoSta's 9 robot coordinates by name")


def joint_states_sensor_data_qos():
    lines = receive("joint_state", "joint_states", "sensor_data", 500, "sensor_msgs::msg::dds_::JointState_")
    check(any("header stamp wall clock" in l for l in lines), "the header stamp is wall-clock time")


def state_default_qos():
    lines = receive("state", "state", "default", 1000, "tasc_msgs::msg::dds_::State_")
    check(any(re.search(r"q 9, y 11, f_hat 24, mode 1$", l) for l in lines),
          "State (from State.msg) decodes: 9 robot coordinates, 11 outputs, 24 features, mode run")


def stopped_reliable_subscriber():
    """A default-QoS (reliable) subscriber, matched and then SIGSTOPped for the whole run: it never
    acknowledges. The writer keeps the last 10 for it, so the publisher never waits for it: every
    cycle's state is published, none dropped or timed out, the loop's ring drops nothing."""
    sub = subprocess.Popen(subscriber("joint_state", "joint_states", "default", 1, "--never-take"),
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV)
    sub2 = subprocess.Popen(subscriber("state", "state", "default", 1, "--never-take"),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV)
    run = start_run("stopped", 4)
    for s, what in ((sub, "joint_states"), (sub2, "state")):
        line = s.stdout.readline().strip()  # blocks until it matched (its --timeout bounds it)
        check(line.endswith("reliable, volatile"), "the %s subscriber matched the writer: %s" % (what, line))
        s.send_signal(signal.SIGSTOP)
    summary, err = finish_run(run, (0, 1))
    for s in (sub, sub2):
        s.send_signal(signal.SIGCONT)
        s.kill()
        s.wait()
    rt = summary["realtime"]
    m = re.search(r"dds: \S+ on domain \d+: (\d+) states published, (\d+) dropped, (\d+) timed out", err)
    if not m:
        fail("no dds line in the run's stderr: " + err)
    published, dropped, timed_out = (int(x) for x in m.groups())
    print("run: %d cycles, %d overruns, %d missed periods; dds: %d published, %d dropped, %d timed out"
          % (rt["cycles"], rt["overruns"], rt["missed_periods"], published, dropped, timed_out))
    check(rt["ring"]["dropped"] == 0 and rt["ring"]["pushed"] == rt["cycles"],
          "the loop's ring dropped nothing (%d records for %d cycles)" % (rt["ring"]["pushed"], rt["cycles"]))
    check(dropped == 0 and timed_out == 0, "the publisher kept up: no state dropped between the logging thread "
          "and the publisher, no write timed out")
    check(published == rt["cycles"], "every cycle's state was published (%d of %d)" % (published, rt["cycles"]))
    check(rt["cycles"] + rt["missed_periods"] == rt["periods"], "the run went through all its periods")


def flow_yaml(text):
    """The YAML flow mapping of a `ros2 topic pub` line ({a: 1, b: [{c: x}]}) as Python values."""
    toks = [t.strip() for t in re.findall(r"[{}\[\],:]|[^{}\[\],:]+", text) if t.strip()]
    pos = [0]

    def take(expect=None):
        t = toks[pos[0]]
        if expect and t != expect:
            fail("YAML %r: %r expected at %r" % (text, expect, t))
        pos[0] += 1
        return t

    def value():
        t = take()
        if t in "{[":
            close, out = ("}", {}) if t == "{" else ("]", [])
            while toks[pos[0]] != close:
                if t == "{":
                    k = take()
                    take(":")
                    out[k] = value()
                else:
                    out.append(value())
                if toks[pos[0]] == ",":
                    take()
            take(close)
            return out
        if re.fullmatch(r"-?\d+", t):
            return int(t)
        if re.fullmatch(r"-?(\d+\.\d*|\.\d+|\d+)([eE][-+]?\d+)?", t):
            return float(t)
        return t.strip("'\"")

    v = value()
    if pos[0] != len(toks):
        fail("YAML %r: trailing %r" % (text, toks[pos[0]:]))
    return v


def command_session():
    """The session of docs/ros2.md as written there: `tasc run --dds --dds-commands --seconds 120`,
    then each `ros2 topic pub ... /tasc/command tasc_msgs/msg/Command "{...}"` of the page, sent with
    the types of Command.msg; every one gets its reply, accepted, and the last (mode 3) ends the
    run with exit status 4."""
    import shlex
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import msg_idl
    with open(DOC) as f:
        doc = f.read()
    check("tasc run --dds --dds-commands --seconds 120\n" in doc, "the page starts the run with --dds-commands")
    pubs = re.findall(r"^\$ (ros2 topic pub .*)$", doc, re.M)
    check(len(pubs) >= 2, "the page has %d ros2 topic pub commands" % len(pubs))
    pkg = os.path.join(os.path.dirname(DOC), "..", "bindings", "ros2", "tasc_msgs")
    fields = dict(msg_idl.parse_msg(os.path.join(pkg, "msg", "Command.msg"), "tasc_msgs")[0])
    run = subprocess.Popen([TASC, "run", "--dds", "--dds-commands", "--seconds", "120", "--no-plots", "--json",
                            "--out", os.path.join(WORK, "session"), "--domain", DOMAIN, "--namespace", NS],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        # As the page does first: `ros2 topic echo --once /tasc/joint_states` (the run is running).
        echo = subprocess.run(subscriber("joint_state", "joint_states", "default", 1), capture_output=True,
                              text=True, timeout=90, env=ENV)
        check(echo.returncode == 0, "the run publishes joint_states (%s)" % echo.stderr.strip())
        for line in pubs:
            args = shlex.split(line)
            check(args[:3] == ["ros2", "topic", "pub"] and "--once" in args and "-w" in args,
                  "%s: publishes once, after waiting for the subscription" % line)
            check(args[-3:-1] == ["/tasc/command", "tasc_msgs/msg/Command"], "%s: /tasc/command, Command" % line)
            msg = flow_yaml(args[-1])
            cmd = [SUB, "command", "--prefix", "rt/" + NS, "--domain", DOMAIN, "--timeout", "30"]
            for k, v in msg.items():
                if k not in fields:
                    fail("%s: '%s' is not a field of Command.msg" % (line, k))
                if k in ("client", "id", "mode"):
                    cmd += ["--" + k, str(v)]
                else:
                    for nv in v:
                        cmd += ["--set", k, "%s=%r" % (nv["name"], float(nv["value"]))]
            r = subprocess.run(cmd, capture_output=True, text=True, timeout=60, env=ENV)
            print(r.stdout.strip())
            m = re.search(r"^reply: client (\S*), id (\d+), accepted (true|false), reason '(.*)', applied_cycle (\d+)$",
                          r.stdout, re.M)
            check(r.returncode == 0 and m is not None, "%s: one reply (stderr %s)" % (line, r.stderr.strip()))
            check(m.group(1) == str(msg["client"]) and int(m.group(2)) == msg["id"], "the reply echoes client and id")
            check(m.group(3) == "true" and m.group(4) == "" and int(m.group(5)) > 0,
                  "accepted, applied at cycle %s" % m.group(5))
        out, err = run.communicate(timeout=60)
    finally:
        if run.poll() is None:
            run.kill()
            run.communicate()
    check(run.returncode == 4, "the stop command ended the run, exit status 4 (got %d)" % run.returncode)
    summary = json.loads(out)
    check(summary["seconds"] < 100, "the run ended at %.1f s, before its 120 s" % summary["seconds"])


CASES = {f.__name__: f for f in (joint_states_default_qos, joint_states_sensor_data_qos, state_default_qos,
                                  stopped_reliable_subscriber, command_session)}
if CASE not in CASES:
    fail("unknown case " + CASE)
CASES[CASE]()
print("PASS " + CASE)
