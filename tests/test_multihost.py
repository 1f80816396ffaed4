"""The system across four hosts: Linux network namespaces on a private bridge.

    A 198.18.0.1  omniNames + RH_HandCtrlWrapper (a serverTransportRule admits A, B, C)
    B 198.18.0.2  RMRCStandIn
    C 198.18.0.3  RHUnitSim, and the operator's tools (rtshell, rh-gripper)
    D 198.18.0.4  an outsider

Every component is given only ``corba.endpoints: <its address>:`` and
``corba.nameservers: 198.18.0.1:2809``; tools run in a host with ``ip netns exec``. What
the wrapper writes is recorded on A by tests/netprobe.py, so it is seen also while B's
and C's links are cut. Namespaces, bridge and veths are named after this process and
removed at the end; when they cannot be made the tests fail with the reason.
"""
import contextlib
import datetime
import json
import os
import re
import sys
import time

import pytest

import rtsupport
from rh_client import codes
from rh_lab import netns, processes, rtcconf, system as rhsystem
from rh_lab.system import RMRC, UNIT, WRAPPER
from rh_tools import rh_gripper

NAMING = "198.18.0.1:2809"
PLACEMENT = {WRAPPER: "a", RMRC: "b", UNIT: "c"}
STATUS_RATE = 20.0
WIDTH_TIMEOUT = float(rhsystem.TOLERANT[WRAPPER]["width_timeout"])
JOINTVEL_TIMEOUT = float(rhsystem.TOLERANT[WRAPPER]["jointvel_timeout"])
SLACK = 0.3
"""s beyond a watchdog's timeout that a stop may take: the cycle that notices it, and one
descheduling of a Python process on a two-core machine running the whole system."""
PROBE = os.path.join(rtsupport.REPO, "tests", "netprobe.py")
RH_GRIPPER = os.path.join(rtsupport.BIN, "rh-gripper")
RH_SUPERVISE = os.path.join(rtsupport.BIN, "rh-supervise")
HEAL_WITHIN = 2.0   # s after the link is back: the bound for the supervisor
LINK_SPECS = ["%s.%s>%s.%s" % link for link in rhsystem.LINKS]


def transport_rules(hosts):
    """The wrapper's corba.args: OpenRTM's defaults, then admit localhost and ``hosts``
    (docs/reliability.md, access rules), refuse everyone else."""
    rules = ['-ORBserverTransportRule "localhost tcp"']
    rules += ['-ORBserverTransportRule "%s/255.255.255.255 tcp"' % h.address for h in hosts]
    rules.append('-ORBserverTransportRule "* none"')
    return "-ORBclientCallTimeOutPeriod 10000 -ORBinConScanPeriod 0 " + " ".join(rules)


@contextlib.contextmanager
def four_hosts():
    """A fresh lab of hosts a, b, c, d; fails the test when it cannot be made."""
    hosts = netns.Lab(["a", "b", "c", "d"])
    try:
        hosts.create()
    except (netns.NetnsError, OSError) as err:
        hosts.close()
        pytest.fail("cannot create the network namespaces of the multi-host tests (they need "
                    "root and iproute2): %s" % err)
    try:
        yield hosts
    finally:
        hosts.close()
    assert hosts.remaining() == [], "left behind: %s" % hosts.remaining()


@pytest.fixture
def lab():
    """Hosts of this test alone: a system of a test never meets another's."""
    with four_hosts() as hosts:
        yield hosts


class Deployment:
    """The four-host system in a lab: started by host, wired and commanded from C."""

    def __init__(self, lab, workdir):
        self.lab, self.workdir = lab, str(workdir)
        self.group = rhsystem.members()
        extra = {m.instance: {"%s.%s.conf.default.%s" % (m.category, m.type_name, k): v
                              for k, v in m.config.items()} for m in self.group}
        extra[WRAPPER]["Manipulator.RH_HandCtrlWrapper.conf.default.status_rate"] = "%g" % STATUS_RATE
        extra[WRAPPER]["corba.args"] = transport_rules([lab["a"], lab["b"], lab["c"]])
        self.system = rhsystem.System(workdir=self.workdir, naming=NAMING, start_naming=False,
                                      extra_conf=extra, group=self.group)
        self.children = {}
        self.profile = os.path.join(self.workdir, "system.xml")
        with open(self.profile, "w", encoding="utf-8") as f:
            f.write(rhsystem.profile_xml(NAMING, group=self.group))

    def env(self, host):
        return rtsupport.child_env(RTCTREE_ORB_ARGS="-ORBendPoint;giop:tcp:%s:" % host.address)

    def log(self, name):
        return os.path.join(self.workdir, name + ".log")

    # -- processes -----------------------------------------------------------------------
    def start(self):
        a = self.lab["a"]
        logdir = os.path.join(self.workdir, "omninames")
        os.makedirs(logdir, exist_ok=True)
        a.start([processes.omninames_binary(), "-start", "2809", "-logdir", logdir,
                 "-ORBendPoint", "giop:tcp:%s:2809" % a.address], self.log("omniNames"))
        for m in self.group:
            self.start_component(m)
        self.wait_registered(list(PLACEMENT))
        return self

    def start_component(self, member):
        host = self.lab[PLACEMENT[member.instance]]
        conf = rtcconf.write(os.path.join(self.workdir, "rtc-%s.conf" % member.instance),
                             *self.system.conf_keys(member, endpoint=host.address))
        self.children[member.instance] = host.start(
            [sys.executable, "-m", "rtmlite.rtcd", "-f", conf], self.log(member.instance),
            env=self.env(host), cwd=os.path.dirname(member.path()))

    def wait_registered(self, instances, timeout=60):
        result = self.python("c", PROBE, "wait", NAMING, self.lab["c"].address,
                             "%d" % timeout, *instances, timeout=timeout + 10)
        assert result.returncode == 0, "not registered: %s%s\n%s" % (
            result.stdout, result.stderr, self.logs())

    def logs(self):
        return "\n".join("--- %s\n%s" % (name, child.output()[-3000:])
                         for name, child in self.children.items())

    # -- commands in a host --------------------------------------------------------------
    def python(self, host, *argv, timeout=60):
        return self.lab[host].run([sys.executable] + list(argv), env=self.env(self.lab[host]),
                                  cwd=rtsupport.REPO, timeout=timeout)

    def tool(self, host, command, *args, timeout=60):
        argv = [os.path.join(rtsupport.BIN, command)] + [str(a) for a in args]
        return self.lab[host].run(argv, env=self.env(self.lab[host]), cwd=rtsupport.REPO,
                                  timeout=timeout)

    def rtshell(self, host, command, *args):
        result = self.tool(host, command, *args)
        assert result.returncode == 0, "%s %s on %s: %s%s" % (command, " ".join(args), host,
                                                              result.stdout, result.stderr)
        return result

    def gripper(self, host, *args, timeout=60):
        return self.tool(host, "rh-gripper", "--naming", NAMING, *args, timeout=timeout)

    def path(self, instance, port=None):
        return "/%s/%s.rtc%s" % (NAMING, instance, ":" + port if port else "")

    def wire_with_rtcon(self, host="c"):
        """Connect the four links with rtcon and activate the three components with
        rtact, as a user does from a desktop."""
        for src, sport, dst, dport in rhsystem.LINKS:
            self.rtshell(host, "rtcon", self.path(src, sport), self.path(dst, dport))
        self.activate(host=host)
        return self

    def activate(self, instances=tuple(PLACEMENT), host="c"):
        for instance in instances:
            self.rtshell(host, "rtact", self.path(instance))

    def connectors(self):
        """{"SRC.PORT>DST.PORT": [ids the source lists, ids the target lists]}, seen
        from A (reachable throughout)."""
        result = self.python("a", PROBE, "connectors", NAMING, self.lab["a"].address, "-",
                             *LINK_SPECS)
        assert result.returncode == 0, result
        return json.loads(result.stdout)

    def wired(self):
        """Whether every connector of the system is listed by both its ports."""
        return all(src and dst and set(src) & set(dst)
                   for src, dst in self.connectors().values())

    def supervise(self):
        """rh-supervise on C with the system's RTSProfile: it restores, activates and
        keeps the system wired; returns once all four connectors are there."""
        c = self.lab["c"]
        self.supervisor = c.start([RH_SUPERVISE, "--interval", "0.1", self.profile],
                                  self.log("supervisor"), env=self.env(c), cwd=rtsupport.REPO)
        rtsupport.wait_until(lambda: "keeping 4 connectors" in self.supervisor.output()
                             or not self.supervisor.alive(), 60, what="the supervisor's start")
        assert self.supervisor.alive(), self.supervisor.output()
        rtsupport.wait_until(self.wired, 20, interval=0.2, what="the system wired")

    def remade(self):
        """{connector id: time.time() it was made again} from the supervisor's log."""
        made = {}
        for line in self.supervisor.output().splitlines():
            if " made again " in line:
                stamp = datetime.datetime.strptime(line[:23], "%Y-%m-%d %H:%M:%S,%f")
                connector_id = line.split(": connector ")[1].split()[0]
                made[connector_id] = stamp.timestamp()
        return made

    def probe(self, name="probe"):
        """Record the wrapper's JointGripVel (100 Hz) and GripperStatus (each) on A."""
        out = os.path.join(self.workdir, name + ".out")
        a = self.lab["a"]
        child = a.start([sys.executable, PROBE, "record", NAMING, a.address, out,
                         WRAPPER + ".JointGripVel@100", WRAPPER + ".GripperStatus"],
                        self.log(name), env=self.env(a), cwd=rtsupport.REPO)
        record = Record(out)
        rtsupport.wait_until(lambda: record.ready() or not child.alive(), 30, what="the probe")
        assert child.alive(), child.output()
        return record


class Record:
    """The lines tests/netprobe.py wrote: (port, arrival, stamp, values)."""

    def __init__(self, path):
        self.path = path

    def ready(self):
        if not os.path.exists(self.path):
            return False
        with open(self.path, encoding="utf-8") as f:
            return "ready" in f.read()

    def samples(self, port):
        rows = []
        with open(self.path, encoding="utf-8") as f:
            for line in f:
                fields = line.split()
                if len(fields) >= 3 and fields[0].endswith("." + port):
                    rows.append((float(fields[1]), float(fields[2]),
                                 [float(v) for v in fields[3:]]))
        return rows

    def status(self):
        return [values for _, _, values in self.samples("GripperStatus")]


@pytest.fixture
def deployment(lab, tmp_path):
    yield Deployment(lab, tmp_path).start()


@pytest.fixture(scope="class")
def wired(tmp_path_factory):
    """One system on hosts of its own for the tests that leave it wired (but the last):
    wired with rtcon from C, activated from C."""
    with four_hosts() as hosts:
        yield Deployment(hosts, tmp_path_factory.mktemp("wired")).start().wire_with_rtcon()


def moving(record, mode):
    return any(int(s[0]) == mode for s in record.status())


# ---- the lab itself ---------------------------------------------------------------------

def test_hosts_reach_each_other_and_nothing_else(lab):
    script = ("import socket, sys\n"
              "s = socket.socket(); s.settimeout(2)\n"
              "try:\n    s.connect((sys.argv[1], 9))\nexcept ConnectionRefusedError:\n"
              "    print('refused')\nexcept OSError as e:\n    print('unreachable', e)\n")
    reply = lab["d"].run([sys.executable, "-c", script, lab["a"].address])
    assert reply.stdout.strip() == "refused", reply     # a host answered (nothing on port 9)
    routes = lab["c"].run(["ip", "route"]).stdout
    assert routes.split() [:1] == ["198.18.0.0/24"] and "default" not in routes, routes
    outside = lab["c"].run([sys.executable, "-c", script, "198.19.0.1"]).stdout
    assert outside.startswith("unreachable"), outside
    assert set(lab.remaining()) >= {h.namespace for h in lab.hosts.values()}


def test_the_default_endpoint_is_the_address_on_the_route_to_the_naming_service(lab):
    script = ("import sys; from rh_client.orb import endpoint_for\n"
              "print(' '.join(endpoint_for(a) for a in sys.argv[1:]))")
    result = lab["c"].run([sys.executable, "-c", script, NAMING, "127.0.0.1:2809",
                           "localhost:2809", "198.19.0.1:2809"], env=rtsupport.child_env())
    # remote; loopback; loopback by name; no route at all (the naming service is
    # unreachable then anyway): loopback
    assert result.stdout.split() == ["198.18.0.3", "127.0.0.1", "127.0.0.1", "127.0.0.1"], result


# ---- outages ------------------------------------------------------------------------------

def _cut_mid_motion(deployment, seconds):
    """Close from C, cut B's and C's links mid-motion for ``seconds``; (record, t_cut,
    t_back) with time.time() stamps (the clock of the wrapper's samples)."""
    record = deployment.probe()
    assert deployment.gripper("c", "close").returncode == 0
    rtsupport.wait_until(lambda: moving(record, codes.Mode.CLOSING), 10, what="closing")
    b, c = deployment.lab["b"], deployment.lab["c"]
    t_cut = time.time()
    b.link_down()
    c.link_down()
    back = time.monotonic() + seconds
    rtsupport.wait_until(lambda: time.monotonic() >= back, seconds + 5, interval=0.05,
                         what="the end of the outage")
    t_back = time.time()
    b.link_up()
    c.link_up()
    return record, t_cut, t_back


def _check_stopped_and_still(deployment, record, t_cut, t_back):
    """The gripper stopped within width_timeout, the joints within jointvel_timeout
    (for the rest of the outage), nothing moved unasked, the wrapper is still ACTIVE."""
    grip = record.samples("JointGripVel")
    moving_after = [stamp for _, stamp, v in grip if v[6] != 0 and stamp > t_cut]
    assert not moving_after or max(moving_after) <= t_cut + WIDTH_TIMEOUT + SLACK, \
        "gripper still commanded %.3f s after the cut" % (max(moving_after) - t_cut)
    joints_late = [stamp for _, stamp, v in grip
                   if t_cut + JOINTVEL_TIMEOUT + SLACK < stamp < t_back and any(v[:6])]
    assert not joints_late, "joint velocities %.3f s after the cut" % (joints_late[0] - t_cut)
    stops = [s for s in record.status() if int(s[0]) == codes.Mode.STANDBY
             and int(s[4]) == codes.Reason.WATCHDOG]
    assert stops, record.status()[-5:]
    after = [v for _, stamp, v in grip if stamp > t_cut + WIDTH_TIMEOUT + SLACK]
    assert after and all(v[6] == 0 for v in after), "the gripper moved unasked"
    assert all(int(s[0]) == codes.Mode.STANDBY for s in record.status()[-3:])
    mode = deployment.gripper("a", "mode")
    assert mode.returncode == 0 and mode.stdout.split()[0] == "0", mode   # ACTIVE, STANDBY


def _settle(seconds):
    until = time.monotonic() + seconds
    rtsupport.wait_until(lambda: time.monotonic() >= until, seconds + 5, interval=0.05,
                         what="%g s" % seconds)


# ---- wired, commanded and watched from C; then cut ----------------------------------------

class TestOneSystem:
    """One system for these tests (class-scoped, stopped before the next tests start)."""

    def test_rtcon_from_c_wires_all_four_connections(self, wired):
        record = wired.probe("probe-wiring")
        rtsupport.wait_until(lambda: len(record.samples("JointGripVel")) > 20, 20,
                             what="JointGripVel on A")
        rows = record.samples("JointGripVel")
        assert any(any(abs(v) > 0 for v in values[:6]) for _, _, values in rows), \
            "no joint velocity from RMRC on B reached the wrapper"
        for src, sport, dst, dport in rhsystem.LINKS:
            out = wired.rtshell("c", "rtcat", "-l", wired.path(src, sport)).stdout
            assert "Connected to  " + wired.path(dst, dport) in out, out
        assert wired.gripper("c", "cond").stdout.split()[0] == str(int(codes.Condition.OPEN))

    def test_close_and_open_from_c_and_watch_from_c_shows_the_motion(self, wired):
        c = wired.lab["c"]
        watch_log = wired.log("watch")
        watch = c.start([RH_GRIPPER, "--naming", NAMING, "watch"], watch_log, env=wired.env(c),
                        cwd=rtsupport.REPO)
        rtsupport.wait_until(lambda: "OPEN" in watch.output() or not watch.alive(), 30,
                             what="the first status line of watch")
        closed = wired.gripper("c", "close", "--wait")
        assert closed.returncode == 0, closed
        assert "OBJECT_GRASPED" in closed.stdout, closed
        opened = wired.gripper("c", "open", "--wait")
        assert opened.returncode == 0, opened
        rtsupport.wait_until(lambda: watch.output().count("STANDBY") >= 2, 10,
                             what="watch showing the end of the open")
        assert watch.alive(), watch.output()
        assert watch.stop() == 0
        lines = watch.output().splitlines()
        kinds = [line.split()[1] for line in lines[1:] if len(line.split()) > 1]
        assert "CLOSING" in kinds and "OPENING" in kinds, watch.output()
        assert kinds.index("CLOSING") < kinds.index("OPENING"), watch.output()

    def test_a_watcher_the_component_cannot_reach_says_so(self, wired):
        """Loopback endpoint on C: the wrapper on A pushes to its own 127.0.0.1 and drops the
        connector; watch gets nothing, says so and exits 8 instead of waiting for ever."""
        result = wired.gripper("c", "--endpoint", "127.0.0.1", "watch", timeout=30)
        assert result.returncode == 8, result
        assert "no GripperStatus sample" in result.stderr, result

    def test_rh_port_on_c_prints_and_logs_ports_of_a(self, wired, tmp_path):
        """rh-port on C, its endpoint the default (C's address on the route to the naming
        service on A): the wrapper on A pushes to it; every connector released."""
        ports = [wired.path(WRAPPER, "GripperStatus"), wired.path(WRAPPER, "Th")]
        before = [wired.rtshell("c", "rtcat", "-l", port).stdout for port in ports]
        shown = wired.tool("c", "rh-port", "--naming", NAMING, "print",
                           "RH_HandCtrlWrapper0:GripperStatus", "--count", "3")
        assert shown.returncode == 0 and len(shown.stdout.splitlines()) == 3, shown
        out = tmp_path / "th.csv"
        logged = wired.tool("c", "rh-port", "log", wired.path(WRAPPER, "Th"), "--duration",
                            "1", "--out", out)
        assert logged.returncode == 0, logged
        assert "rows of RH_HandCtrlWrapper0.Th" in logged.stdout, logged
        assert [wired.rtshell("c", "rtcat", "-l", port).stdout for port in ports] == before

    def test_the_transport_rule_admits_a_b_c_and_refuses_d(self, wired):
        for host in ("a", "b", "c"):
            result = wired.gripper(host, "mode")
            assert result.returncode == 0, (host, result)
        refused = wired.gripper("d", "open")     # its first call, get_ports, is refused
        assert refused.returncode == rh_gripper.EXIT["not_found"], refused
        assert "does not answer: COMM_FAILURE" in refused.stderr, refused
        assert wired.gripper("c", "mode").stdout.split()[0] == str(int(codes.Mode.STANDBY))

    def test_link_outage_without_supervisor_leaves_the_system_unwired(self, wired):
        """OpenRTM's rule: a failed push drops the connector; nothing puts it back."""
        record, t_cut, t_back = _cut_mid_motion(wired, 2)
        _settle(3)
        _check_stopped_and_still(wired, record, t_cut, t_back)
        assert not wired.wired(), wired.connectors()

    def test_after_the_outage_the_operators_rtcon_lines_wire_it_again(self, wired):
        """The outage above can leave a half on a port whose disconnect notification was
        lost (OpenRTM's rule then refuses ``rtcon U:ThPos W:ThPos`` from C). The operator
        re-runs rtcon from C for each connection that is gone: a port holding a dead half
        asks its peer, drops it and accepts; then close and open complete. (The last test
        of the wired system.)"""
        halves = {link: (src, dst) for link, (src, dst) in wired.connectors().items()
                  if not set(src) & set(dst)}
        print("after the outage: %s" % ", ".join(
            "%s (%d+%d halves)" % (link, len(src), len(dst)) for link, (src, dst) in
            sorted(halves.items())))
        for names in ("%s.ThPos>%s.ThPos" % (UNIT, WRAPPER),
                      "%s.JointGripVel>%s.JointGripVel" % (WRAPPER, UNIT)):
            assert names in halves, wired.connectors()      # the two lines are needed
        for src, sport, dst, dport in rhsystem.LINKS:
            if "%s.%s>%s.%s" % (src, sport, dst, dport) in halves:
                wired.rtshell("c", "rtcon", wired.path(src, sport), wired.path(dst, dport))
        assert wired.wired(), wired.connectors()
        assert all(len(src) == 1 and len(dst) == 1 for src, dst in wired.connectors().values())
        for command, ended in (("close", "CLOSED"), ("open", "OPEN")):
            result = wired.gripper("c", command, "--wait")
            assert result.returncode == 0 and ended in result.stdout, result


@pytest.mark.parametrize("seconds", [2, 10])
def test_link_outage_with_supervisor_heals_within_2s(deployment, seconds):
    deployment.supervise()
    record, t_cut, t_back = _cut_mid_motion(deployment, seconds)
    rtsupport.wait_until(deployment.wired, 20, interval=0.2, what="wired again")
    _settle(1.5)      # the links' late drops, if any, and their repair
    _check_stopped_and_still(deployment, record, t_cut, t_back)
    final = deployment.connectors()
    remade = deployment.remade()
    wired_at = []
    for src, dst in final.values():
        (connector_id,) = set(src) & set(dst)
        wired_at.append(remade.get(connector_id, t_back))   # not remade: it survived
    print("outage %d s: wired again %.2f s after the link came back" % (
        seconds, max(wired_at) - t_back))
    assert max(wired_at) - t_back <= HEAL_WITHIN, (final, remade, deployment.supervisor.output())
    closed = deployment.gripper("c", "close", "--wait")
    assert closed.returncode == 0, closed


# ---- a host killed and restarted ----------------------------------------------------------

def test_rmrc_host_killed_and_restarted_is_wired_again_not_activated(deployment):
    deployment.supervise()
    record = deployment.probe()
    b = deployment.lab["b"]
    t_kill = time.time()
    killed = b.kill()
    assert killed
    rtsupport.wait_until(lambda: any(stamp > t_kill + JOINTVEL_TIMEOUT + SLACK
                                     for _, stamp, _ in record.samples("JointGripVel")), 10,
                         what="samples after the kill")
    late = [stamp for _, stamp, v in record.samples("JointGripVel")
            if stamp > t_kill + JOINTVEL_TIMEOUT + SLACK and any(v[:6])]
    assert not late, "joint velocities after RMRC died"
    assert deployment.gripper("a", "mode").returncode == 0     # the wrapper stays ACTIVE
    b.restart(killed)
    rtsupport.wait_until(deployment.wired, 30, interval=0.2, what="wired again")
    assert "was restarted" in deployment.supervisor.output()
    state = deployment.rtshell("c", "rtcat", deployment.path(RMRC)).stdout
    assert "Inactive" in state, state              # the supervisor activates nothing
    deployment.activate([RMRC])
    t_active = time.time()
    rtsupport.wait_until(lambda: any(stamp > t_active and any(v[:6])
                                     for _, stamp, v in record.samples("JointGripVel")), 20,
                         what="joint velocities from the restarted RMRC")
    closed = deployment.gripper("c", "close", "--wait")
    assert closed.returncode == 0, closed


# ---- the deployment guide, as written ----------------------------------------------------

GUIDE = os.path.join(rtsupport.REPO, "docs", "deployment.md")
LAB_HOST_OF = {"ctrl": "a", "rmrc": "b", "desk": "c"}   # the guide's hosts -> the lab's


def guide_addresses():
    """(the guide's example network as ADDRESS/MASK, {its example address: the lab host})
    from the guide's own host table, so that the test follows the guide as written."""
    with open(GUIDE, encoding="utf-8") as f:
        text = f.read()
    network = re.search(r"example lab network (\d+\.\d+\.\d+\.0)/24", text).group(1)
    hosts = {address: LAB_HOST_OF[name] for name, address in re.findall(
        r"^\| `(\w+)`[^|]*\| (\d+\.\d+\.\d+\.\d+) \|", text, re.MULTILINE)}
    assert sorted(hosts.values()) == sorted(LAB_HOST_OF.values()), hosts
    return network + "/255.255.255.0", hosts


def guide_blocks():
    """{the paragraph that introduces a code block: its text} of docs/deployment.md."""
    blocks, paragraph, inside, intro = {}, [], None, ""
    with open(GUIDE, encoding="utf-8") as f:
        for line in f:
            if line.startswith("```"):
                if inside is None:
                    inside = []
                else:
                    blocks[intro] = "".join(inside)
                    inside = None
            elif inside is not None:
                inside.append(line)
            elif line.strip():
                paragraph.append(line.strip())
                intro = " ".join(paragraph)
            else:
                paragraph = []
    return blocks


def in_lab(text, lab):
    """The guide's text with the lab's addresses for its example ones."""
    network, hosts = guide_addresses()
    text = text.replace(network, "198.18.0.0/255.255.255.0")
    for example, host in hosts.items():
        text = text.replace(example, lab[host].address)
    return text.replace(".venv/", sys.prefix + "/")


def block(blocks, words):
    """The one code block whose introduction has ``words``."""
    (text,) = [t for intro, t in blocks.items() if words in intro]
    return text


def test_the_three_host_lab_of_the_deployment_guide_runs_as_written(lab, tmp_path):
    """ctrl = a, rmrc = b, desk = c: omniNames and the three rtc.conf files of the guide,
    then its desk commands (rtresurrect, rtstart, rh-gripper close --wait, rtstop) and its
    way of reading the published address."""
    blocks = guide_blocks()
    env = rtsupport.child_env()
    env.pop("RTCTREE_ORB_ARGS")          # the guide: rtshell's calls need no endpoint
    ctrl, rmrc, desk = lab["a"], lab["b"], lab["c"]
    naming = in_lab(block(blocks, "The naming service, on the lab address"), lab)
    naming = naming.split("\n\n")[0].replace("/var/tmp/omninames", str(tmp_path / "omninames"))
    os.makedirs(str(tmp_path / "omninames"))
    ctrl.start(["bash", "-c", naming.replace("\\\n", " ")], str(tmp_path / "omniNames.log"),
               env=env)
    for host, name in ((ctrl, "rtc-wrapper.conf"), (ctrl, "rtc-unit.conf"),
                       (rmrc, "rtc-rmrc.conf")):
        conf = tmp_path / name
        conf.write_text(in_lab(block(blocks, "`%s`" % name), lab))
        host.start([sys.executable, "-m", "rtmlite.rtcd", "-f", str(conf)],
                   str(tmp_path / (name + ".log")), env=env, cwd=rtsupport.REPO)
    waited = desk.run([sys.executable, PROBE, "wait", "%s:2809" % ctrl.address,
                       desk.address, "60", WRAPPER, UNIT, RMRC], env=env, timeout=80)
    assert waited.returncode == 0, waited
    commands = in_lab(block(blocks, "The system's RTSProfile for this naming service"), lab)
    for line in commands.splitlines():
        command = line.split("#")[0].strip()
        if not command or command.endswith(" watch"):
            continue
        result = desk.run(["bash", "-c", command], env=env, cwd=str(tmp_path), timeout=90)
        assert result.returncode == 0, (command, result)
        if " close --wait" in command:
            assert "CLOSED" in result.stdout and "OBJECT_GRASPED" in result.stdout, result
    address = in_lab(block(blocks, "Read the published address from the reference"), lab)
    result = desk.run(["bash", "-c", address], env=env, cwd=str(tmp_path), timeout=60)
    assert "IIOP 1.2 %s " % ctrl.address in result.stdout, result
