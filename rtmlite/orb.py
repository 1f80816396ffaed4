"""The process's single ORB and root POA, shared by every servant of the runtime.

OpenRTM keeps one ORB per process (owned by the Manager); ports and services that
are created by component code without arguments find it here.
"""
import threading

from omniORB import CORBA, PortableServer

_lock = threading.Lock()
_orb = None
_poa = None


def init(args=()):
    """Initialise the ORB once with omniORB command-line style args; return it."""
    global _orb, _poa
    with _lock:
        if _orb is None:
            orb_ = CORBA.ORB_init(["rtmlite"] + list(args), CORBA.ORB_ID)
            try:    # omniORB opens the endpoints here: INITIALIZE when one cannot be made
                poa_ = orb_.resolve_initial_references("RootPOA")
                poa_._get_the_POAManager().activate()
            except Exception:
                orb_.destroy()      # so that init() can be called again with other args
                raise
            _orb, _poa = orb_, poa_
        return _orb


def orb():
    """The ORB; raises RuntimeError before init() so misuse is loud."""
    if _orb is None:
        raise RuntimeError("rtmlite ORB not initialised: create the Manager (or call rtmlite.orb.init) first")
    return _orb


def poa():
    """The root POA (activated), for activating servants."""
    orb()
    return _poa


def activate(servant):
    """Activate servant in the root POA and return its object reference."""
    poa().activate_object(servant)
    return poa().servant_to_reference(servant)


def deactivate(servant):
    """Deactivate servant; a servant that is not active is ignored."""
    try:
        poa().deactivate_object(poa().servant_to_id(servant))
    except (PortableServer.POA.ServantNotActive, PortableServer.POA.ObjectNotActive,
            PortableServer.POA.WrongPolicy):
        pass


def shutdown(timeout=None):
    """Destroy the ORB (idempotent). ``shutdown(True)`` waits for the calls the ORB is
    serving; with a timeout (s) that wait is given up after it (the ORB is left to the
    process's exit) and the result is False."""
    global _orb, _poa
    with _lock:
        the_orb, _orb, _poa = _orb, None, None
    if the_orb is None:
        return True
    def destroy():
        the_orb.shutdown(True)
        the_orb.destroy()
    if timeout is None:
        destroy()
        return True
    outcome = []
    def run():
        try:
            destroy()
            outcome.append(None)
        except Exception as err:    # raised in the caller's thread below
            outcome.append(err)
    thread = threading.Thread(target=run, daemon=True, name="rtmlite-orb-shutdown")
    thread.start()
    thread.join(timeout)
    if outcome and outcome[0] is not None:
        raise outcome[0]
    return bool(outcome)
