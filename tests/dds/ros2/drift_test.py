#!/usr/bin/python3
"""The .msg / IDL check fails on drift: each case changes one thing in a copy of tasc's IDL, the
tasc_msgs package or ROS 2's messages, and msg_idl.py check must exit 1 with a line naming it.
The unchanged copy must pass first (so each failure is the change's).

usage: drift_test.py SOURCE_DIR WORKDIR
"""
import os
import shutil
import subprocess
import sys

SRC, WORK = sys.argv[1], sys.argv[2]
CHECKER = os.path.join(SRC, "tests/dds/ros2/msg_idl.py")
IDL = "bindings/dds/idl/tasc_msgs.idl"
PKG = "bindings/ros2/tasc_msgs"
ROS = "tests/dds/ros2/ros2_msgs"

# (what, file, old text, new text, what the check must say)
CASES = [
    ("a field renamed in the IDL", IDL, "sequence<double> z_age;", "sequence<double> z_ages;",
     "tasc_msgs/State (", "field 15 is 'z_age' in the .msg, 'z_ages' in the IDL"),
    ("a type changed in the .msg", PKG + "/msg/State.msg", "float64 t ", "float32 t ",
     "field 't': .msg 'float32' is IDL 'float', the IDL has 'double'"),
    ("two fields swapped in the .msg", PKG + "/msg/CommandReply.msg",
     "bool accepted\nstring reason", "string reason\nbool accepted",
     "field 2 is 'reason' in the .msg, 'accepted' in the IDL"),
    ("a sequence bound in the IDL", IDL, "sequence<double> q;", "sequence<double, 64> q;",
     "field 'q': .msg 'float64[]' is IDL 'sequence<double>', the IDL has 'sequence<double, 64>'"),
    ("a bound in the .msg", PKG + "/msg/Fault.msg", "string node ", "string<=32 node ",
     "field 'node': .msg 'string<=32' is IDL 'string<32>', the IDL has 'string'"),
    ("a fixed array in the .msg", PKG + "/msg/NamedValue.msg", "float64 value", "float64[3] value",
     "field 'value': .msg 'float64[3]' is IDL 'double[3]', the IDL has 'double'"),
    ("a field added to the .msg", PKG + "/msg/DriveState.msg", "string state", "string state\nuint32 code",
     ".msg field 2 'uint32 code' is not in the IDL"),
    ("a field added to the IDL", IDL, "  double value;    // SI units", "  double value; double scale; // SI units",
     "field 2 is 'valid' in the .msg, 'scale' in the IDL"),
    ("a nested type changed", PKG + "/msg/Diagnostics.msg", "DriveState[] drives", "Fault[] drives",
     "field 'drives': .msg 'tasc_msgs/Fault[]' is IDL 'sequence<tasc_msgs::msg::dds_::Fault_>', the IDL has "
     "'sequence<tasc_msgs::msg::dds_::DriveState_>'"),
    ("signedness changed in the IDL", IDL, "unsigned long long applied_cycle;", "long long applied_cycle;",
     "field 'applied_cycle': .msg 'uint64' is IDL 'unsigned long long', the IDL has 'long long'"),
    ("a .msg the IDL does not have", PKG + "/msg/Extra.msg", None, "string x\n",
     "tasc_msgs/Extra (", "the IDL has no struct tasc_msgs::msg::dds_::Extra_"),
    ("the type name rmw_cyclonedds expects", IDL, "struct CommandReply_ {", "struct CommandReply {",
     "struct tasc_msgs::msg::dds_::CommandReply is not named <pkg>::msg::dds_::<Name>_"),
    ("the dds_ module", IDL, "module dds_ {\n\n// Mode", "module dds {\n\n// Mode",
     "struct tasc_msgs::msg::dds::State_ is not named"),
    ("appendable instead of final", IDL, "struct Fault_ {", "@appendable struct Fault_ {",
     "@appendable; rmw_cyclonedds' types are @final"),
    ("a constant's value", PKG + "/msg/Command.msg", "MODE_HOLD=2", "MODE_HOLD=4",
     "constant MODE_HOLD is 'uint8 MODE_HOLD=4', the IDL has 'octet MODE_HOLD = 2'"),
    ("a constant only in the .msg", PKG + "/msg/State.msg", "uint8 MODE_STOP=3", "uint8 MODE_STOP=3\nuint8 MODE_X=4",
     "constant MODE_X=4 is not in the IDL"),
    ("a .msg left out of the build", PKG + "/CMakeLists.txt", '  "msg/Fault.msg"\n', "",
     "msg/Fault.msg is not in rosidl_generate_interfaces"),
    ("a message of another package without the dependency", PKG + "/msg/Fault.msg", "string text",
     "string text\nbuiltin_interfaces/Time stamp", "messages use builtin_interfaces; no <depend>builtin_interfaces"),
    ("ROS 2's JointState against tasc's IDL", ROS + "/sensor_msgs/msg/JointState.msg", "float64[] effort\n", "",
     "sensor_msgs/JointState (", "IDL field 4 'sequence<double> effort' is not in the .msg"),
    ("ROS 2's Time against tasc's IDL", ROS + "/builtin_interfaces/msg/Time.msg", "int32 sec", "int64 sec",
     "field 'sec': .msg 'int64' is IDL 'long long', the IDL has 'long'"),
]


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def fresh_copy():
    root = os.path.join(WORK, "copy")
    shutil.rmtree(root, ignore_errors=True)
    for d in (PKG, ROS):
        shutil.copytree(os.path.join(SRC, d), os.path.join(root, d))
    os.makedirs(os.path.dirname(os.path.join(root, IDL)))
    shutil.copy(os.path.join(SRC, IDL), os.path.join(root, IDL))
    return root


def run_check(root):
    cmd = [sys.executable, CHECKER, "check", os.path.join(root, IDL), "--package", os.path.join(root, PKG)]
    for p in ("builtin_interfaces", "std_msgs", "sensor_msgs"):
        cmd += ["--dep", os.path.join(root, ROS, p)]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
    return r.returncode, r.stdout + r.stderr


os.makedirs(WORK, exist_ok=True)
rc, out = run_check(fresh_copy())
if rc != 0:
    fail("the unchanged copy does not pass:\n" + out)
print("ok: the unchanged copy passes")
for case in CASES:
    what, path, old, new, expect = case[0], case[1], case[2], case[3], case[4:]
    root = fresh_copy()
    full = os.path.join(root, path)
    if old is None:
        text = new
    else:
        with open(full) as f:
            text = f.read()
        if text.count(old) != 1:
            fail("%s: '%s' is not once in %s (the case is out of date)" % (what, old, path))
        text = text.replace(old, new)
    with open(full, "w") as f:
        f.write(text)
    rc, out = run_check(root)
    if rc != 1:
        fail("%s: the check exited %d, not 1:\n%s" % (what, rc, out))
    drift = [l for l in out.splitlines() if l.startswith("DRIFT: ")]
    if not any(all(e in l for e in expect) for l in drift):
        fail("%s: no DRIFT line with %s:\n%s" % (what, " and ".join(repr(e) for e in expect), out))
    print("ok: %s: %s" % (what, next(l for l in drift if all(e in l for e in expect))))
print("PASS drift: %d changes, each one detected" % len(CASES))
