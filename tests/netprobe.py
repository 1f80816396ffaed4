"""Look at the system from inside a host of a netns lab (tests/test_multihost.py).

    python tests/netprobe.py record NAMING ENDPOINT OUT COMPONENT.PORT[@RATE] ...
    python tests/netprobe.py wait NAMING ENDPOINT TIMEOUT COMPONENT ...
    python tests/netprobe.py connectors NAMING ENDPOINT - SRC.PORT>DST.PORT ...

record: taps each port (periodic at RATE Hz, else "new") and appends one line per sample to OUT:
``<port> <arrival time.time()> <sample tm as seconds> <values...>``; "ready" once every
tap is connected. Runs until SIGTERM; the taps are released on the way out.
wait: exits 0 once every component is bound in the naming service and answers, 1 after
TIMEOUT s (saying what is missing).
connectors: prints JSON {"SRC.PORT>DST.PORT": [ids on SRC.PORT, ids on DST.PORT]}, the
connectors between the two ports as each port lists them (null: the port did not answer).
"""
import json
import signal
import sys
import threading
import time

from rh_client.errors import RTCError
from rh_client.naming import Naming
from rh_client.orb import exit_process, get_orb, shutdown_orb
from rh_client.ports import Tap, find_port


def wait(naming_address, endpoint, timeout, instances):
    naming = Naming(get_orb(endpoint=endpoint), naming_address)
    deadline = time.monotonic() + float(timeout)
    missing = list(instances)
    while missing and time.monotonic() < deadline:
        for instance in list(missing):
            try:
                naming.find_component(instance)[1].get_component_profile()
                missing.remove(instance)
            except Exception:   # not bound yet, stale entry, naming not up: try again
                pass
        time.sleep(0.1)
    if missing:
        print("not registered after %s s: %s" % (timeout, ", ".join(missing)))
    shutdown_orb()
    exit_process(1 if missing else 0)


def connectors(naming_address, endpoint, _, specs):
    naming = Naming(get_orb(endpoint=endpoint), naming_address)

    def port(name):
        component, _, port_name = name.rpartition(".")
        return find_port(naming.find_component(component)[1], port_name)

    def held(on, other):
        try:
            return sorted(p.connector_id for p in on.get_connector_profiles()
                          if any(q._is_equivalent(other) for q in p.ports))
        except Exception:   # the port does not answer
            return None
    found = {}
    for spec in specs:
        try:
            source, target = (port(name) for name in spec.split(">"))
        except RTCError:   # not bound, or a stale entry of a killed process
            found[spec] = [None, None]
            continue
        found[spec] = [held(source, target), held(target, source)]
    print(json.dumps(found))
    shutdown_orb()
    exit_process(0)


def record(naming_address, endpoint, out_path, specs):
    orb = get_orb(endpoint=endpoint)
    naming = Naming(orb, naming_address)
    out = open(out_path, "a", buffering=1, encoding="utf-8")
    lock = threading.Lock()
    taps = []

    def recorder(label):
        def record(sample):
            line = "%s %.6f %.6f %s\n" % (label, time.time(), sample.tm.sec + sample.tm.nsec * 1e-9,
                                          " ".join("%.6g" % v for v in sample.data))
            with lock:
                out.write(line)
        return record

    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *a: stop.set())
    try:
        for spec in specs:
            name, _, rate = spec.partition("@")
            component, _, port = name.rpartition(".")
            rtc = naming.find_component(component)[1]
            extra = {"dataport.publisher.push_rate": rate} if rate else None
            taps.append(Tap(orb, find_port(rtc, port), recorder(name),
                                   name="netprobe", subscription="periodic" if rate else "new",
                                   extra=extra))
        with lock:
            out.write("ready\n")
        stop.wait()
    finally:
        for tap in taps:
            tap.close()
        shutdown_orb()
    out.close()
    exit_process(0)


if __name__ == "__main__":
    COMMANDS = {"record": record, "wait": wait, "connectors": connectors}
    COMMANDS[sys.argv[1]](sys.argv[2], sys.argv[3], sys.argv[4], sys.argv[5:])
