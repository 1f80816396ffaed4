"""What the numbers were measured on: cores, CPU model, kernel, interpreters, omniORB."""
import json
import os
import platform
import subprocess

_PROBE = """
import importlib.metadata, importlib.util, json, platform, omniORB
v = None
if importlib.util.find_spec("OpenRTM_aist"):
    v = importlib.metadata.version("OpenRTM-aist-Python")
print(json.dumps({"python": platform.python_version(), "omniorb": omniORB.coreVersion(),
                  "openrtm_aist": v}))
"""


def cpu_model():
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def interpreter(python):
    """Python, omniORB and OpenRTM_aist versions as seen by the interpreter ``python``."""
    try:
        out = subprocess.run([python, "-c", _PROBE], capture_output=True, text=True,
                             timeout=60, check=True).stdout
        return json.loads(out)
    except (OSError, subprocess.SubprocessError, ValueError) as err:
        return {"error": str(err)}


def describe(pythons):
    """Machine facts plus the versions of each interpreter in pythons ({role: path})."""
    return {
        "cores": os.cpu_count(),
        "cpu_model": cpu_model(),
        "kernel": platform.release(),
        "loadavg_at_start": list(os.getloadavg()),
        "interpreters": {role: dict(path=path, **interpreter(path))
                         for role, path in pythons.items()},
    }
