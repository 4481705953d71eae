"""One HELICS value federate, and the exchange every hydrofmu federate follows.

**Publications and subscriptions.** A federate publishes each of its values as a global
publication ``<federate>/<name>`` (a double; a value is sent only when it changed, HELICS
holds the others) and takes each input from the publication whose key it subscribes to.

**Initial values.** The federate publishes its initial values in initialisation mode and
enters executing mode at time 0; then, at the times ``k * INIT_TICK`` (k = 1 ...
``init_iterations``, the same for every federate), it reads its inputs, settles its models
on them when they changed, publishes what changed and requests the next of those times. A
chain of N federates settles in N of them. After the last one an input that still changed is
an error naming it. These are ordinary time requests: HELICS grants one only when every
federate the federate depends on has published what it had to say before it. (Iterations
at one time, which HELICS offers for this, are no such barrier: in HELICS 3.6 a federate was
granted an iteration before the values of its inputs had arrived, and the iterative entry
into executing mode deadlocked now and then in a cycle of three federates.)

**Steps.** At each step time ``t_n = n h`` the federate reads its inputs (what the others
published after their step to ``t_n``), steps to ``t_(n+1)``, publishes, and requests
``t_(n+1)``, uninterruptible: Jacobi exchange, as hydrofmu's master exchanges values between
its FMUs, so a federation gives the run of its parts in one process to the bit.

**Failure.** :meth:`Link.fail` raises a global error that ends the whole federation: every
other federate's next HELICS call raises, and it stops too.
"""
from __future__ import annotations

import select
import signal
import socket
import threading
from typing import Callable, Mapping, Sequence

from ..params import ParameterError
from .options import CORE_TYPES, INIT_ITERATIONS

INIT_TICK = 1e-9
"""[s] the spacing of the initial-value exchanges before the first step (HELICS's default
time resolution)"""

HELICS_MISSING = ("hydrofmu's federates need HELICS: pip install \"hydrofmu[helics]\" (or pip "
                  "install helics)")

LOOPBACK = "127.0.0.1"
DEFAULT_PORT = 23404
"""HELICS's zmq broker port"""

HEARTBEAT = "--tick=500ms --timeout=4s --networktimeout=2s"
"""a federate whose broker has gone fails within some 5 s (HELICS's default: 30 s), and one
that finds no broker gives up after 5 attempts of 2 s"""


class FederationError(RuntimeError):
    """The federation failed: another federate's error, a lost broker, initial values that
    did not settle."""


def import_helics():
    """The helics module, or a ParameterError saying what to install."""
    try:
        import helics
    except ImportError:
        raise ParameterError(HELICS_MISSING) from None
    return helics


def parse_address(text: str, option: str = "--broker") -> tuple[str, int | None]:
    """``HOST`` or ``HOST:PORT``."""
    host, sep, port = text.partition(":")
    if not host or (sep and not port.isdigit()) or (port and not 0 < int(port) < 65536):
        raise ParameterError(f"{option} {text!r}: expected HOST or HOST:PORT")
    return host, int(port) if port else None


def check_options(name: str, core_type: str, init_iterations: int, step: float,
                  broker: str = "") -> None:
    if not name or "/" in name:
        raise ParameterError(f"--name {name!r}: expected a federate name without '/'")
    if core_type not in CORE_TYPES:
        raise ParameterError(f"--core-type {core_type!r}: expected one of "
                             f"{', '.join(CORE_TYPES)}")
    if core_type == "ipc" and broker:
        raise ParameterError(f"--broker {broker}: --core-type ipc's federates meet in this "
                             "machine's interprocess queues, without a broker address")
    if init_iterations < 1:
        raise ParameterError(f"--init-iterations {init_iterations}: expected at least 1")
    if not step > (init_iterations + 1) * INIT_TICK:
        raise ParameterError(f"step {step!r} s: expected more than the initial exchanges' "
                             f"{(init_iterations + 1) * INIT_TICK:g} s")


def port_in_use(host: str, port: int) -> bool:
    """Whether something listens on ``host:port`` already (a broker's port must be free)."""
    with socket.socket() as probe:
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            probe.bind((host, port))
        except OSError:
            return True
    return False


def start_broker(helics, federates: int, core_type: str = "zmq", host: str = LOOPBACK,
                 port: int = DEFAULT_PORT):
    """A broker in this process for ``federates`` federates, on ``host:port`` (the loopback
    address: this machine's federates only; another of this machine's addresses: federates on
    other machines too); a port in use is one line naming it."""
    if core_type == "ipc":  # interprocess queues on this machine: no address, no port
        interface, port = "", None
    elif not 0 < port < 65536:
        raise ParameterError(f"broker port {port}: expected 1 to 65535")
    elif port_in_use(host, port):
        raise ParameterError(f"broker port {host}:{port} is in use (another broker?): choose "
                             "another with --broker-port")
    else:
        interface = "" if host == LOOPBACK else f"--ipv4 --local_interface={host} "
    reuse = "--reuse_address " if core_type == "tcp" else ""  # as zmq does (a port just freed)
    where = "" if port is None else f"--port={port} "
    try:
        broker = helics.helicsCreateBroker(
            core_type, "", f"-f {federates} {interface}{reuse}{where}--loglevel=no_print "
            f"{HEARTBEAT}")
    except helics.HelicsException as error:
        raise FederationError(f"broker on {host}:{port} ({core_type}): {error}") from None
    if not helics.helicsBrokerIsConnected(broker):
        helics.helicsBrokerFree(broker)
        raise FederationError(f"broker on {host}:{port} ({core_type}): it could not listen "
                              "there")
    return broker


def free_port(host: str = LOOPBACK, start: int = DEFAULT_PORT, span: int = 10) -> int:
    """A port with the ``span`` above it free (a zmq broker hands ports next to its own to
    its cores), searched from ``start`` in strides of 20."""
    for port in range(start, start + 2000, 20):
        if not any(port_in_use(host, port + k) for k in range(span)):
            return port
    raise FederationError(f"no free broker port on {host} from {start} to {start + 2000}")


class Link:
    """A value federate with its publications (``names``, published as ``<name>/<each>``)
    and its inputs (``subscriptions``: input name -> publication key)."""

    def __init__(self, helics, name: str, names: Sequence[str],
                 subscriptions: Mapping[str, str], broker: str = "", core_type: str = "zmq"):
        self.helics, self.name = helics, name
        info = helics.helicsCreateFederateInfo()
        helics.helicsFederateInfoSetCoreTypeFromString(info, core_type)
        helics.helicsFederateInfoSetCoreInitString(info, self._core_init(broker, core_type))
        helics.helicsFederateInfoSetFlagOption(info, helics.HELICS_FLAG_UNINTERRUPTIBLE, True)
        helics.helicsFederateInfoSetIntegerProperty(
            info, helics.HELICS_PROPERTY_INT_CONSOLE_LOG_LEVEL, helics.HELICS_LOG_LEVEL_NO_PRINT)
        where = broker or "the local default"
        try:
            self.fed = helics.helicsCreateValueFederate(name, info)
        except helics.HelicsException as error:
            raise FederationError(f"federate {name}: cannot join the broker at {where} "
                                  f"({core_type}): {error}") from None
        try:
            self._publications = [helics.helicsFederateRegisterGlobalPublication(
                self.fed, f"{name}/{each}", helics.HELICS_DATA_TYPE_DOUBLE, "")
                for each in names]
            self._inputs = {target: helics.helicsFederateRegisterSubscription(self.fed, key, "")
                            for target, key in subscriptions.items()}
        except helics.HelicsException as error:
            helics.helicsFederateFree(self.fed)
            raise FederationError(f"federate {name}: {error}") from None
        self._sent: list[float | None] = [None] * len(self._publications)
        self.time = 0.0
        self._interrupts = _CtrlC(self)

    @staticmethod
    def _core_init(broker: str, core_type: str) -> str:
        options = ["--federates=1", "--loglevel=no_print", HEARTBEAT]
        if broker and core_type != "ipc":  # ipc: the machine's one broker, by its queues
            host, port = parse_address(broker)
            options.append(f"--brokeraddress={host}")
            if port is not None:
                options.append(f"--brokerport={port}")
        return " ".join(options)

    def publish(self, values: Sequence[float]) -> None:
        """Each value that changed since it was last published."""
        for i, value in enumerate(values):
            if value != self._sent[i]:
                self.helics.helicsPublicationPublishDouble(self._publications[i], value)
                self._sent[i] = value

    def received(self) -> dict[str, float]:
        """Every input's value now."""
        return {target: self.helics.helicsInputGetDouble(handle)
                for target, handle in self._inputs.items()}

    def request(self, time: float) -> None:
        """On to ``time``; a grant at another time (a broker not keeping to the protocol) is
        an error."""
        granted = self.helics.helicsFederateRequestTime(self.fed, time)
        if abs(granted - time) > INIT_TICK / 2:
            raise FederationError(f"federate {self.name}: asked for t = {time:.9g} s, granted "
                                  f"t = {granted:.9g} s")
        self.time = time

    def initial_exchange(self, initial: Callable[[], Sequence[float]] | None,
                         settle: Callable[[dict[str, float]], Sequence[float]],
                         iterations: int = INIT_ITERATIONS) -> dict[str, float]:
        """The initial values (see the module's docstring): ``initial()`` gives the values to
        publish in initialisation mode (None: a federate whose models need the others' values
        first publishes at the first exchange), ``settle(inputs)`` those after the models
        took ``inputs``. Returns the inputs the models settled on."""
        helics = self.helics
        helics.helicsFederateEnterInitializingMode(self.fed)
        if initial is not None:
            self.publish(initial())
        helics.helicsFederateEnterExecutingMode(self.fed)
        inputs: dict[str, float] | None = None
        for k in range(1, iterations + 1):
            latest = self.received()
            if latest != inputs:
                inputs = latest
                self.publish(settle(inputs))
            self.request(k * INIT_TICK)
        for target, value in self.received().items():
            if value != inputs[target]:
                raise FederationError(
                    f"federate {self.name}: the initial values did not settle in {iterations} "
                    f"exchanges: {target} was {inputs[target]!r}, then {value!r} (raise "
                    "--init-iterations, the same for every federate)")
        return inputs

    def interrupt(self, message: str) -> None:
        """From another thread: the federate's HELICS call under way (a time request waiting
        for a process that has died) raises with ``message``."""
        try:
            self.helics.helicsFederateLocalError(self.fed, -2, message[:1000])
        except Exception:  # the federate has finished already
            pass

    def fail(self, message: str) -> None:
        """End the whole federation with this error (nothing if it has gone already)."""
        try:
            self.helics.helicsFederateGlobalError(self.fed, -1, message[:1000])
        except Exception:  # the broker has gone: nobody is left to tell
            pass

    def disconnect(self) -> None:
        self.helics.helicsFederateDisconnect(self.fed)

    def close(self) -> None:
        self._interrupts.stop()
        self.helics.helicsFederateFree(self.fed)


class _CtrlC:
    """Ctrl-C while the main thread waits in HELICS (for a federate that never comes, or one
    that hangs): Python would run its handler only when the call returns, so a thread that
    sees the signal on the interpreter's wake-up descriptor (written at once, in C) makes the
    call return (:meth:`Link.interrupt`); the KeyboardInterrupt follows as usual. In the main
    thread only (elsewhere there are no signals to see)."""

    def __init__(self, link: Link):
        self._done = threading.Event()
        self._thread = None
        if threading.current_thread() is not threading.main_thread():
            return
        self._read, self._write = socket.socketpair()
        for end in (self._read, self._write):
            end.setblocking(False)
        try:
            self._previous = signal.set_wakeup_fd(self._write.fileno(),
                                                  warn_on_full_buffer=False)
        except ValueError:  # not the main interpreter
            self._read.close()
            self._write.close()
            return

        def watch() -> None:
            while not self._done.is_set():
                ready, _, _ = select.select([self._read], [], [], 0.2)
                if ready:
                    try:
                        signals = self._read.recv(64)
                    except BlockingIOError:
                        continue
                    if signal.SIGINT in signals:
                        link.interrupt(f"federate {link.name}: interrupted (Ctrl-C)")

        self._thread = threading.Thread(target=watch, daemon=True)
        self._thread.start()

    def stop(self) -> None:
        if self._thread is None:
            return
        self._done.set()
        self._thread.join()
        self._thread = None
        signal.set_wakeup_fd(self._previous)
        self._read.close()
        self._write.close()
