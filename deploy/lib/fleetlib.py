"""Starting, watching and summarising a coopnav fleet (used by deploy/fleet and the tests).

Every child is started in its own session and is stopped by its PID (SIGTERM, then SIGKILL
after a grace period); the fleet's PIDs are written to DIR/pids so that a test can check
that none is left behind.
"""
import json
import os
import re
import shutil
import signal
import statistics
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import securitylib  # noqa: E402

STOP_GRACE_S = 10.0
MAX_STACKS = 4  # gdb takes seconds per process; the first few hung ones tell enough


class ConfigError(Exception):
    """Bad command line or configuration: nothing was started."""


def build_dir(repo):
    return Path(os.environ.get("COOPNAV_BUILD_DIR", repo / "build"))


def effective_config(repo, configs, sets):
    tool = build_dir(repo) / "bin" / "coopnav-config"
    if not tool.exists():
        raise ConfigError(f"{tool} not found: build first (drop --no-build)")
    cmd = [str(tool), "--json"]
    for c in configs:
        cmd += ["--config", c]
    for s in sets:
        cmd += ["--set", s]
    vendor = os.environ.get("COOPNAV_DDS_VENDOR")
    if vendor:
        cmd += ["--set", f"dds.vendor={vendor}"]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        raise ConfigError(p.stderr.strip().replace("coopnav-config: ", ""))
    return json.loads(p.stdout)


def is_coopnav(pid):
    """True while PID is alive and still a coopnav executable (a reused PID, or a zombie, is not)."""
    try:
        with open(f"/proc/{pid}/cmdline", "rb") as f:
            return b"coopnav-" in f.read()
    except OSError:
        return False


def pid_alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    # A zombie is not alive: its parent just has not reaped it yet.
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(")")[-1].split()[0] != "Z"
    except OSError:
        return False


def stop_pids(pids, grace=5.0):
    """SIGTERM, then SIGKILL after `grace`, each PID that is still a coopnav executable (the
    fleet's children live in sessions of their own: a driver that had to be killed leaves them
    behind). Returns the PIDs it signalled."""
    mine = [pid for pid in pids if is_coopnav(pid)]
    for pid in mine:
        try:
            os.kill(pid, signal.SIGTERM)
        except ProcessLookupError:
            pass
    deadline = time.monotonic() + grace
    while time.monotonic() < deadline and any(is_coopnav(pid) for pid in mine):
        time.sleep(0.1)
    for pid in mine:
        if is_coopnav(pid):
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
    return mine


def write_stacks(pid, path):
    """Every thread's stack of a running process into `path`, with gdb; False (nothing
    written) if gdb is not installed. The process runs on once gdb detaches."""
    gdb = shutil.which("gdb")
    if gdb is None:
        return False
    with open(path, "w") as f:
        try:
            subprocess.run([gdb, "-p", str(pid), "-batch", "-ex", "thread apply all bt"],
                           stdout=f, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, timeout=60)
        except subprocess.TimeoutExpired:
            f.write("gdb did not finish within 60 s\n")
    try:
        os.kill(pid, signal.SIGCONT)  # a gdb cut short can leave it stopped
    except OSError:
        pass
    return True


def lower_priority(niceness):
    """Run in a child between fork and exec: nice `niceness`, for its session's autogroup too.

    Every child starts its own session (start_new_session: a Ctrl-C in the terminal reaches
    the driver only, which stops the children in order). Where the kernel groups tasks by
    session (kernel.sched_autogroup_enabled=1, Debian's default), CFS first shares the CPU
    equally between the groups and applies a task's nice only inside its group: a vehicle alone
    in its session at nice 10 then weighs as much as an owner at 0, and a hundred of them
    starve it (measured, N = 100 at real time: an owner's main thread waited 67.6 s on the
    run queue and ran 1.1 s; docs/PERFORMANCE.md). The group's own nice is its
    /proc/self/autogroup; raising it needs no privilege. Kernels without autogroups have no
    such file, and the task's nice is all there is."""
    os.nice(niceness)
    try:
        with open("/proc/self/autogroup", "w") as f:
            f.write(str(niceness))
    except OSError:
        pass


class Fleet:
    """The processes of one run."""

    def __init__(self, out):
        self.out = out
        self.children = {}  # name -> Popen
        self.logs = []
        self.stacks_taken = 0  # processes that did not stop on SIGTERM
        (out / "logs").mkdir(parents=True, exist_ok=True)
        self.pid_file = open(out / "pids", "w")

    def start(self, name, argv, niceness=0):
        log = open(self.out / "logs" / f"{name}.log", "w")
        self.logs.append(log)
        p = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                             start_new_session=True,
                             preexec_fn=(lambda: lower_priority(niceness)) if niceness else None)
        self.children[name] = p
        self.pid_file.write(f"{p.pid} {name}\n")
        self.pid_file.flush()
        return p

    def running(self, prefix=""):
        return [n for n, p in self.children.items() if n.startswith(prefix) and p.poll() is None]

    def stop(self, names):
        procs = [(n, self.children[n]) for n in names if self.children[n].poll() is None]
        for _, p in procs:
            try:
                os.kill(p.pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
        deadline = time.monotonic() + STOP_GRACE_S
        for name, p in procs:
            try:
                p.wait(timeout=max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                self.take_stacks(name, p.pid)
                os.kill(p.pid, signal.SIGKILL)
                p.wait()

    def take_stacks(self, name, pid):
        """A process that does not stop on SIGTERM hangs: its main loop would have seen the
        request within one control tick (session 34: an N = 150 vehicle's log ended 10 minutes
        before the end of the run, and SIGKILL left no clue). Its threads' stacks go to
        logs/NAME-stacks.txt, with gdb if installed, for the first MAX_STACKS such processes."""
        self.stacks_taken += 1
        if self.stacks_taken > MAX_STACKS:
            return
        path = self.out / "logs" / f"{name}-stacks.txt"
        if write_stacks(pid, path):
            print(f"  {name} (pid {pid}) did not stop within {STOP_GRACE_S:.0f} s of SIGTERM: its "
                  f"threads' stacks are in {path}; SIGKILL", file=sys.stderr)

    def stop_all(self):
        self.stop(list(self.children))
        for log in self.logs:
            log.close()
        self.pid_file.close()


PROFILE_MARGIN = 8  # participant indices beyond the fleet's (tools, a restarted process)


FAST_INITIAL_PEERS = re.compile(r"\n *<initialPeersList>.*?</initialPeersList>", re.S)


def fleet_vendors(cfg, own_sets):
    """The DDS vendors a fleet's processes use: dds.vendor (both for mixed) and any vehicle's own."""
    named = {cfg["dds.vendor"]} | {a.split("=", 1)[1].strip() for extra in own_sets.values()
                                   for a in extra if a.split("=", 1)[0].strip() == "dds.vendor"}
    return {"fastdds", "cyclonedds"} if "mixed" in named else named


def dds_profiles(repo, cfg, out, participants, fast_multicast_only=False, fast_server=False):
    """The vendor XML of deploy/dds/ with its participant-index range sized to this fleet.

    Unicast discovery on loopback probes every index of the range (Fast: initial peers,
    Cyclone: MaxAutoParticipantIndex), so the shipped 400 costs a fleet of 20 twenty times
    the discovery traffic it needs. fast_multicast_only (a fleet without Cyclone processes)
    drops Fast's initial peers: SPDP multicast finds every Fast participant, and the initial
    peers cost one unicast datagram per index at every announcement (101 idle participants:
    4108 -> 951 datagrams/s, median discovery 8.4 -> 0.9 s; tests/benchmark/discovery.py).
    fast_server (dds.fastdds_discovery, see fast_discovery) makes every Fast participant a
    client of the fleet's discovery server, whose own file is dds/fastdds-server.xml.
    A configuration that names its own files is kept."""
    size = participants + PROFILE_MARGIN
    folder = out / "dds"
    folder.mkdir(parents=True, exist_ok=True)

    def sized_copy(name, tag, edit=None, name_out=None):
        text = (repo / "deploy" / "dds" / name).read_text()
        shipped = f"<{tag}>400</{tag}>"
        assert shipped in text, f"deploy/dds/{name} changed"
        text = text.replace(shipped, f"<{tag}>{size}</{tag}>")
        path = folder / (name_out or name)
        path.write_text(edit(text) if edit else text)
        return path

    def without_initial_peers(text):
        assert FAST_INITIAL_PEERS.search(text), "deploy/dds/fastdds.xml changed: no initialPeersList"
        return FAST_INITIAL_PEERS.sub("", text)

    args = []
    if cfg["dds.fastdds_profiles"] == "builtin":
        if fast_server:
            domain = cfg["dds.domain_id"]
            sized_copy("fastdds.xml", "maxInitialPeersRange",
                       lambda text: as_discovery_server(without_initial_peers(text), domain),
                       name_out="fastdds-server.xml")
            fast = sized_copy("fastdds.xml", "maxInitialPeersRange",
                              lambda text: as_discovery_client(without_initial_peers(text), domain))
        else:
            fast = sized_copy("fastdds.xml", "maxInitialPeersRange",
                              without_initial_peers if fast_multicast_only else None)
        args += ["--set", f"dds.fastdds_profiles={fast}"]
    if cfg["dds.cyclonedds_uri"] == "builtin":
        args += ["--set", f"dds.cyclonedds_uri=file://{sized_copy('cyclonedds.xml', 'MaxAutoParticipantIndex')}"]
    return args


# Fast DDS discovery server (dds.fastdds_discovery): coopnav-discovery-server, started first
# (its main.cpp says why not Fast's own tool or the observer). Its port is below the RTPS
# range (7400 + 250 x domain and up), one per domain, so parallel fleets in different domains
# do not meet; the GUID prefix is Fast's default server prefix with the domain id as server id.
DISCOVERY_SERVER_PORT_BASE = 7100


def discovery_server_port(domain):
    return DISCOVERY_SERVER_PORT_BASE + domain


def discovery_server_prefix(domain):
    return f"44.53.{domain:02x}.5f.45.50.52.4f.53.49.4d.41"


FAST_DISCOVERY_CONFIG = "<discovery_config>"


def server_locator(domain):
    return (f"<locator><udpv4><address>127.0.0.1</address><port>{discovery_server_port(domain)}</port>"
            "</udpv4></locator>")


def as_discovery_client(text, domain):
    """deploy/dds/fastdds.xml (initial peers removed) as a client of the fleet's server."""
    assert FAST_DISCOVERY_CONFIG in text, "deploy/dds/fastdds.xml changed: no discovery_config"
    return text.replace(FAST_DISCOVERY_CONFIG, FAST_DISCOVERY_CONFIG + f"""
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <RemoteServer prefix="{discovery_server_prefix(domain)}">
                <metatrafficUnicastLocatorList>{server_locator(domain)}</metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>""")


def as_discovery_server(text, domain):
    """deploy/dds/fastdds.xml (initial peers removed) as the fleet's discovery server."""
    assert FAST_DISCOVERY_CONFIG in text and "<rtps>" in text, "deploy/dds/fastdds.xml changed"
    text = text.replace("<rtps>", f"<rtps>\n        <prefix>{discovery_server_prefix(domain)}</prefix>", 1)
    return text.replace(FAST_DISCOVERY_CONFIG, f"""<metatrafficUnicastLocatorList>{server_locator(domain)}</metatrafficUnicastLocatorList>
          {FAST_DISCOVERY_CONFIG}
            <discoveryProtocol>SERVER</discoveryProtocol>""")


def fast_discovery(cfg, vendors, network):
    """How this fleet's Fast DDS participants discover each other: "multicast" (simple
    discovery, the default) or "server" (dds.fastdds_discovery=server: one discovery server,
    coopnav-discovery-server, with which each participant exchanges its endpoints instead of
    with every other participant). "server" where the fleet does not allow it is a ConfigError.
    Not the default: at N = 100 it removed the start-up burst, but with Fast DDS 2.9.1 it left
    readers matched to writers whose data never came in 3 of 4 runs (docs/PERFORMANCE.md,
    "Fast DDS discovery through a server")."""
    if cfg["dds.fastdds_discovery"] == "multicast":
        return "multicast"
    refused = []
    if vendors != {"fastdds"}:
        refused.append("every process must use Fast DDS (a Cyclone DDS participant cannot be a client)")
    if network is not None:
        refused.append("not with a fleet split across network namespaces (the server listens on loopback)")
    if cfg["security.enabled"]:
        refused.append("not with security.enabled")
    if cfg["dds.fastdds_profiles"] != "builtin":
        refused.append("needs dds.fastdds_profiles=builtin (deploy/fleet writes the client and server files)")
    if refused:
        raise ConfigError("dds.fastdds_discovery=server: " + "; ".join(refused))
    return "server"


SECURE_DOMAIN_MAX = securitylib.DOMAIN_MAX


def process_names(n, k):
    """deploy/fleet's names of a fleet's processes (logs, PID file, identities, namespaces)."""
    return ["observer"] + [f"infrastructure-{j}" for j in range(k)] + [f"vehicle-{i}" for i in range(n)]


def security_profiles(cfg, out, vendor_args, n, k):
    """security.enabled: {process name: [--set args]} giving each process its identity in
    its own copy of the sized vendor file (dds_profiles), or {} when security is off.
    Raises ConfigError before anything starts on a configuration that cannot be secured or
    on missing, unreadable or invalid security files."""
    if not cfg["security.enabled"]:
        return {}
    vendor = cfg["dds.vendor"]
    if vendor == "mixed":
        raise ConfigError("security.enabled: dds.vendor=mixed is not supported: cross-vendor DDS Security "
                          "sessions are broken upstream (eclipse-cyclonedds/cyclonedds#1547); use one vendor per secure domain")
    if cfg["dds.domain_id"] > SECURE_DOMAIN_MAX:
        raise ConfigError(f"security.enabled: dds.domain_id {cfg['dds.domain_id']} is above {SECURE_DOMAIN_MAX}, "
                          "the largest id Cyclone's governance parser accepts (the PKI's rules cover 0..230)")
    key = "dds.fastdds_profiles" if vendor == "fastdds" else "dds.cyclonedds_uri"
    if cfg[key] != "builtin":
        raise ConfigError(f"security.enabled: needs {key}=builtin (deploy/fleet writes each process's "
                          f"vendor configuration with its identity), not '{cfg[key]}'")
    sized = [a.split("=", 1)[1] for a in vendor_args if a.startswith(key + "=")]
    base_text = Path(sized[0].removeprefix("file://")).read_text()
    names = process_names(n, k)
    try:
        if cfg["security.dir"]:
            folder = Path(cfg["security.dir"]).resolve()
            if not folder.is_dir():
                raise securitylib.PkiError(f"security.dir: {folder} is not a folder")
            for name in names:
                securitylib.verify_files(folder, name)
        else:
            folder = out / "security"
            securitylib.make_pki(folder, n, k)
            # The fleet needs no CA key once its identities are signed: none is left in a run.
            (folder / "ca.key").unlink()
        args = {}
        for name in names:
            files = securitylib.check_files(folder, name)
            if vendor == "fastdds":
                path = out / "dds" / f"{name}.fastdds.xml"
                path.write_text(securitylib.fastdds_profile(base_text, files))
                args[name] = ["--set", f"dds.fastdds_profiles={path}"]
            else:
                path = out / "dds" / f"{name}.cyclonedds.xml"
                path.write_text(securitylib.cyclonedds_config(base_text, files))
                args[name] = ["--set", f"dds.cyclonedds_uri=file://{path}"]
    except securitylib.PkiError as e:
        raise ConfigError(str(e))
    return args


def last_line(path):
    lines = [l for l in Path(path).read_text(errors="replace").splitlines() if l.strip()]
    return lines[-1] if lines else f"see {path}"


def read_json_files(folder):
    out = []
    for f in sorted(Path(folder).glob("*.json")) if Path(folder).is_dir() else []:
        try:
            out.append(json.loads(f.read_text()))
        except (OSError, json.JSONDecodeError):
            pass
    return out


SHARED_KEYS = {"map", "dds.domain_id", "vehicle.id", "infrastructure.id", "run.out_dir"}
SHARED_PREFIXES = ("fleet.", "locality.", "security.")


def per_vehicle_sets(repo, configs, sets, vehicle_sets, n):
    """--vehicle-set ID:KEY=VALUE -> {id: [KEY=VALUE, ...]}, each vehicle's configuration
    validated as a whole before anything starts."""
    out = {}
    for item in vehicle_sets:
        vid, sep, assignment = item.partition(":")
        if not sep or not vid.isdigit() or "=" not in assignment:
            raise ConfigError(f"--vehicle-set {item}: expected ID:KEY=VALUE")
        if int(vid) >= n:
            raise ConfigError(f"--vehicle-set {item}: vehicle {vid} is not below fleet.vehicles ({n})")
        key = assignment.split("=", 1)[0].strip()
        # Keys every process must agree on (the map, everybody's trips, the clock, the domain,
        # the tiles) would give one car a different picture of the run than the others have.
        if key in SHARED_KEYS or key.startswith(SHARED_PREFIXES):
            raise ConfigError(f"--vehicle-set {item}: {key} must be the same for every process; use --set")
        out.setdefault(int(vid), []).append(assignment)
    for vid, extra in out.items():
        effective_config(repo, configs, sets + extra)
    return out


def network_profiles(cfg, vendor_args, network, out):
    """{process name -> [--set args]}-maker for a fleet split across network namespaces: each
    process gets the sized vendor files (dds_profiles) rewritten for its namespace."""
    given = dict(a.split("=", 1) for a in vendor_args if a != "--set")
    for key in ("dds.fastdds_profiles", "dds.cyclonedds_uri"):
        if key not in given:
            raise ConfigError(f"network namespaces: needs {key}=builtin (the run writes each namespace's "
                              f"vendor file), not '{cfg[key]}'")
    cyclone = Path(given["dds.cyclonedds_uri"].removeprefix("file://")).read_text()
    fast = Path(given["dds.fastdds_profiles"]).read_text()
    try:
        files = network.vendor_files(cyclone, fast, out / "dds")
    except Exception as e:  # netns.NetnsError: the shipped files lost what is rewritten
        raise ConfigError(str(e))

    def args_of(name):
        cpath, fpath = files[network.role_of(name)]
        return ["--set", f"dds.fastdds_profiles={fpath}", "--set", f"dds.cyclonedds_uri=file://{cpath}"]
    return args_of


def start_allowance_s(cfg, vendors=None):
    """Wall seconds from the first process's start to sim time 0: fleet.start_allowance_s, or
    when that is 0, time for every process to start (fleet.start_spacing_s apart) and for all of
    them to discover one another before any car moves (secure participants also run a PKI-DH
    handshake with each peer first). Discovery is all-to-all: every participant's builtin
    writers are matched with a reader in every other participant, 3 N (N - 1) reliable pairs,
    so its share grows with N^2. N^2 / 120 s is measured, not derived: at N = 100 on 2 cores a
    start at 9 s left 54-89 % of the first 80-200 s of orders unanswered, and one at 60 s 2.5 %
    (docs/PERFORMANCE.md, "Sim time 0 after discovery"); that one (N^2 / 200) still missed 1.4 %
    of the control ticks, nearly all in the first 12 s of sim time, and 90 s missed 0.04 %: the
    vehicles' loops fall behind for about 80 s from the first start (session 34). At N <= 20
    it adds at most 3.3 s.
    A fleet of Cyclone DDS processes gets the same since session 36: from session 24 on, a fleet
    with any Cyclone process got N^2 / 100 (109 s at N = 100), for a discovery of 100
    participants that took about 90 s. Its reliable heartbeats every 500 ms
    (deploy/dds/cyclonedds.xml, session 35) brought that to 17 s, and Krems N = 100 in real time
    with 92.5 s ran ok on seeds 1 and 2 (RTF 1.0, 0.008 and 0.028 % of the ticks missed, no
    collision). A fleet of both vendors (`vendors`, fleet_vendors; dds.vendor when not given)
    keeps N^2 / 100: the mixed N = 100 fleet is marginal in real time either way (session 36,
    seed 1: with 109 s one run of two ok; the one run with 92.5 s failed, its cars had not heard
    their owners by sim time 18 s, and it collided 7 times; docs/PERFORMANCE.md)."""
    if cfg["fleet.start_allowance_s"] > 0:
        return cfg["fleet.start_allowance_s"]
    if vendors is None:
        vendors = fleet_vendors(cfg, {})
    n = cfg["fleet.vehicles"]
    processes = n + cfg["fleet.infrastructure"] + cfg["fleet.standby_owners"] + 1
    per_pair_s = 1.0 / 100.0 if len(vendors) > 1 else 1.0 / 120.0
    return (2.0 + processes * cfg["fleet.start_spacing_s"] + 0.02 * n + n * n * per_pair_s +
            (2.0 if cfg["security.enabled"] else 0.0))


def run_fleet(repo, configs, sets, out, quiet=False, vehicle_sets=(), network=None):
    """One fleet, every process started by PID and stopped by PID; the summary. `network`, a
    netns.NetworkSplit already created, places each process in its namespace."""
    cfg = effective_config(repo, configs, sets)
    own_sets = per_vehicle_sets(repo, configs, sets, list(vehicle_sets), cfg["fleet.vehicles"])
    out = Path(out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    bindir = build_dir(repo) / "bin"
    n = cfg["fleet.vehicles"]
    # Owners 0..K-1, then the standbys (they take over the crossroads of an owner gone silent).
    k = cfg["fleet.infrastructure"] + cfg["fleet.standby_owners"]
    spacing = cfg["fleet.start_spacing_s"]
    # Vendor files (and under security.enabled the PKI, which takes a while on a busy host)
    # before the clock is set.
    if network is not None and cfg["security.enabled"]:
        raise ConfigError("security.enabled: not supported with a fleet split across network namespaces")
    # Namespaces keep unicast discovery (netns.vendor_files rewrites the peers per namespace).
    vendors = fleet_vendors(cfg, own_sets)
    discovery = fast_discovery(cfg, vendors, network)
    vendor_args = dds_profiles(repo, cfg, out, n + k + 1,
                               fast_multicast_only=network is None and vendors == {"fastdds"},
                               fast_server=discovery == "server")
    own_dds = security_profiles(cfg, out, vendor_args, n, k)
    if network is not None:
        placed = network_profiles(cfg, vendor_args, network, out)
        own_dds = {name: placed(name) for name in process_names(n, k)}
        vendor_args = []
    prefix = network.exec_prefix if network is not None else (lambda _name: [])
    epoch = time.time() + start_allowance_s(cfg, vendors)
    base = []
    for c in configs:
        base += ["--config", str(Path(c).resolve())]
    for s in sets:
        base += ["--set", s]
    vendor_env = os.environ.get("COOPNAV_DDS_VENDOR")
    if vendor_env:
        base += ["--set", f"dds.vendor={vendor_env}"]
    base += vendor_args
    base += ["--set", f"fleet.epoch_unix_s={epoch:.6f}", "--set", f"run.out_dir={out}"]
    (out / "config.json").write_text(json.dumps(cfg, indent=2) + "\n")

    fleet = Fleet(out)
    interrupted = []

    def on_signal(signum, _frame):
        interrupted.append(signum)

    old = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    t_start = time.time()
    timed_out = False
    config_error = None
    try:
        if discovery == "server":
            # Before every client: a client that starts first only waits for it, but start-up
            # is already the busiest time of discovery.
            fleet.start("discovery-server", [str(bindir / "coopnav-discovery-server")] + base +
                        ["--set", f"dds.fastdds_profiles={out / 'dds' / 'fastdds-server.xml'}"])
        # The observer loads the map and draws the trips first: bad input stops the run here.
        observer = fleet.start("observer", prefix("observer") + [str(bindir / "coopnav-observer")] + base +
                               own_dds.get("observer", []))
        while time.time() - t_start < 1.0 + 0.002 * n and observer.poll() is None:
            time.sleep(0.05)
        if observer.poll() == 2:
            raise ConfigError(last_line(out / "logs" / "observer.log"))
        for i in range(k):
            fleet.start(f"infrastructure-{i}", prefix(f"infrastructure-{i}") + [str(bindir / "coopnav-infrastructure")] + base +
                        ["--set", f"infrastructure.id={i}"] + own_dds.get(f"infrastructure-{i}", []))
            time.sleep(spacing)
        for i in range(n):
            extra = [a for s in own_sets.get(i, []) for a in ("--set", s)]
            fleet.start(f"vehicle-{i}", prefix(f"vehicle-{i}") + [str(bindir / "coopnav-vehicle")] + base +
                        ["--set", f"vehicle.id={i}"] + own_dds.get(f"vehicle-{i}", []) + extra,
                        niceness=cfg["fleet.vehicle_niceness"])
            time.sleep(spacing)
        deadline = epoch + cfg["fleet.timeout_s"]
        last_report = 0.0
        while fleet.running("vehicle-") and not interrupted:
            now = time.time()
            if now > deadline:
                timed_out = True
                break
            bad = [name for name, p in fleet.children.items() if p.poll() == 2]
            if bad:
                config_error = last_line(out / "logs" / f"{bad[0]}.log")
                break
            services = ("discovery-server",) if discovery == "server" else ()
            for name in services + ("observer",) + tuple(f"infrastructure-{i}" for i in range(k)):
                p = fleet.children[name]
                if p.poll() is not None and p.returncode != 0 and not getattr(p, "reported", False):
                    p.reported = True
                    print(f"deploy/fleet: {name} exited early with code {p.returncode} "
                          f"(see {out}/logs/{name}.log)", file=sys.stderr)
            if not quiet and now - last_report >= 5.0:
                last_report = now
                done = n - len(fleet.running("vehicle-"))
                print(f"  t={now - epoch:6.1f} s  vehicles done {done}/{n}", file=sys.stderr)
            time.sleep(0.2)
        # Every vehicle may have refused its configuration before the loop looked (a slow start).
        bad = [name for name, p in fleet.children.items() if p.poll() == 2]
        if bad and not config_error:
            config_error = last_line(out / "logs" / f"{bad[0]}.log")
        if not timed_out and not interrupted and not config_error:
            time.sleep(cfg["observer.settle_s"])
    finally:
        fleet.stop_all()
        for s, h in old.items():
            signal.signal(s, h)
    if config_error:
        raise ConfigError(config_error)
    t_end = time.time()
    codes = {name: p.returncode for name, p in fleet.children.items()}
    summary = summarize(cfg, out, codes, epoch, t_start, t_end, timed_out, bool(interrupted))
    # "none" rather than null: experiment and bench-scale write every summary field to CSV.
    summary["fastdds_discovery"] = discovery if "fastdds" in vendors else "none"
    if network is not None:
        summary["network"] = network.stats()
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary


def percentile(values, q):
    if not values:
        return None
    v = sorted(values)
    return v[min(len(v) - 1, int(q * (len(v) - 1) + 0.5))]


def crossroad(v):
    return v["crossroad_coordinations"] > 0


def platoon(v):
    return v["platoon_coordinations"] > 0


def summarize(cfg, out, codes, epoch, t_start, t_end, timed_out, interrupted):
    vehicles = read_json_files(out / "vehicles")
    owners = read_json_files(out / "infrastructure")
    stats = read_json_files(out / "stats")
    obs_file = out / "observer.json"
    obs = json.loads(obs_file.read_text()) if obs_file.exists() else {}
    n = cfg["fleet.vehicles"]
    agents = [v for v in vehicles if v["kind"] == "agent"]
    dynamic = [v for v in vehicles if v["kind"] == "dynamic"]
    # As scenario::make_trips: nearest integer, halves up (std::lround), not Python's round().
    n_dynamic = int(n * cfg["fleet.dynamic_ratio"] + 0.5)
    arrived = [v for v in agents if v["arrived"]]
    delays = [100.0 * (v["trip_s"] - v["free_flow_s"]) / v["free_flow_s"]
              for v in arrived if v["free_flow_s"] > 0]
    last_arrival = max([v["arrival_s"] for v in vehicles if v["arrived"]], default=0.0)
    wall = max(0.0, min(t_end, epoch + last_arrival / cfg["fleet.time_scale"]) - epoch) if last_arrival else t_end - epoch
    # Each vehicle's control loop ticks from sim time 0 until it arrived or the run stopped;
    # its missed ticks are counted over that same span (counting only the arrived cars' trips
    # made the share exceed 1 when most cars never arrived).
    end_sim = max(0.0, (t_end - epoch) * cfg["fleet.time_scale"])
    ticks = sum(v.get("control_ticks_missed", 0) for v in vehicles)
    total_ticks = sum(max(1.0, v["arrival_s"] if v["arrived"] else end_sim) * cfg["vehicle.control_rate_hz"]
                      for v in vehicles)
    miss = min(1.0, ticks / total_ticks) if total_ticks else 0.0
    messages = {}
    for s in stats:
        for topic, c in s.get("topics", {}).items():
            m = messages.setdefault(topic, {k: 0 for k in c})
            for key, value in c.items():
                m[key] = m.get(key, 0) + value
    rt = [o["round_trip_s_median"] for o in owners if o.get("round_trips")]
    sdl = [v.get("sensor_layer", {}) for v in vehicles]
    escape_ms = [t for x in sdl for t in x.get("escape_plan_ms", [])]
    vendors = sorted({v.get("vendor") for v in vehicles + owners if v.get("vendor")})
    summary = {
        "vendor": cfg["dds.vendor"],
        "vendors_used": vendors,
        "map": cfg["map"],
        "seed": cfg["fleet.seed"],
        "vehicles": n,
        "agents": n - n_dynamic,
        "dynamic_obstacles": n_dynamic,
        "infrastructure_processes": cfg["fleet.infrastructure"],
        "standby_owners": cfg["fleet.standby_owners"],
        "crossroads_taken_over": sum(o.get("taken_over", 0) for o in owners),
        "crossroads_given_up": sum(o.get("given_up", 0) for o in owners),
        "processes_started": len(codes),
        "arrived": len(arrived),
        "arrived_dynamic": sum(1 for v in dynamic if v["arrived"]),
        "collisions": obs.get("collisions", None),
        # The collision check covers only cars the observer heard: a car on the road that it
        # never heard (discovery not complete, a starved observer) makes "0 collisions" moot.
        "vehicles_unobserved": sorted({v["vehicle_id"] for v in vehicles if v.get("departed", True)} -
                                      set(obs.get("vehicle_ids_seen", []))) if obs else None,
        # Cars ahead first found inside the follower's stopping distance (heard late or cut in).
        "leaders_found_late": sum(v.get("leaders_found_late", 0) for v in vehicles),
        # Cars we stopped hearing while an owner still heard them, kept where they stood.
        "silent_cars_kept": sum(v.get("silent_cars_kept", 0) for v in vehicles),
        # Crossroad regions a front entered without a decision to (a stop law that could not hold).
        "stop_lines_run": sum(v.get("stop_lines_run", 0) for v in vehicles),
        # Cars near a crossroad whose owner did not list them as heard: writers made anew.
        "writers_renewed": sum(v.get("writers_renewed", 0) for v in vehicles),
        # Processes that made their DDS participant anew (a stall their peers outlived).
        "rejoins": sum(p.get("rejoins", 0) for p in vehicles + owners + ([obs] if obs else [])),
        # Rule 8: stretches where a body leaves its lane on a street, and the holds before them.
        "lane_exits": sum(v.get("lane_exits", 0) for v in vehicles),
        "lane_exit_waits": sum(v.get("lane_exit_waits", 0) for v in vehicles),
        "lane_exit_holds_unclear": sum(v.get("lane_exit_holds_unclear", 0) for v in vehicles),
        "collisions_involving_agents": sum(1 for c in obs.get("collision_list", []) if c["involves_agent"]),
        # The sensor-driven layer (W5): ground-truth obstacles and what the cars did about them.
        "static_obstacles": cfg["obstacles.count"],
        "closed_lanes": cfg["obstacles.closures"],
        # Route layer: D* Lite replans around closed lanes, and trips whose goal they cut off
        # (with the reason each vehicle gave).
        "replans": sum(x.get("replans", 0) for x in sdl),
        "goals_cut_off": {str(v["vehicle_id"]): v["outcome"] for v in vehicles
                          if str(v.get("outcome", "")).startswith("goal cut off")},
        "static_collisions": obs.get("static_collisions", None),
        "dodges": sum(x.get("dodges", 0) for x in sdl),
        "dodges_completed": sum(x.get("dodges_completed", 0) for x in sdl),
        "dodges_aborted": sum(x.get("dodges_aborted", 0) for x in sdl),
        "dodges_deferred": sum(x.get("dodges_deferred", 0) for x in sdl),
        "escape_failures": sum(x.get("escape_failures", 0) for x in sdl),
        "lanes_blocked_seen": sum(x.get("lane_blocked", 0) for x in sdl),
        "escape_plan_ms_median": round(percentile(escape_ms, 0.5), 2) if escape_ms else None,
        "escape_plan_ms_p99": round(percentile(escape_ms, 0.99), 2) if escape_ms else None,
        "sim_time_s": round(last_arrival, 3),
        "wall_time_s": round(wall, 3),
        "time_scale": cfg["fleet.time_scale"],
        "control_deadline_miss_pct": round(100.0 * miss, 3),
        "real_time_factor": round(cfg["fleet.time_scale"] * (1.0 - miss), 3),
        "mean_delay_pct": round(statistics.mean(delays), 2) if delays else None,
        "max_delay_pct": round(max(delays), 2) if delays else None,
        # The study's nine features (MISSION.md "Evaluation").
        "possible_conflicts": sum(o.get("conflicts", 0) for o in owners),
        "crossroad_coordinations_per_agent":
            round(statistics.mean([v["crossroad_coordinations"] for v in agents]), 3) if agents else None,
        "platoon_coordinations_per_agent":
            round(statistics.mean([v["platoon_coordinations"] for v in agents]), 3) if agents else None,
        "mean_crossroad_coordination_s":
            round(sum(v["coordination_time_s"] for v in agents) /
                  max(1, sum(v["crossroad_coordinations"] for v in agents)), 3) if agents else None,
        "max_crossroad_coordination_s": round(max([v["coordination_max_s"] for v in agents], default=0.0), 3),
        "agents_no_coordination": sum(1 for v in agents if not crossroad(v) and not platoon(v)),
        "agents_crossroad_only": sum(1 for v in agents if crossroad(v) and not platoon(v)),
        "agents_platoon_only": sum(1 for v in agents if platoon(v) and not crossroad(v)),
        "agents_both": sum(1 for v in agents if crossroad(v) and platoon(v)),
        "platoon_merges": sum(v["platoon_merges"] for v in agents),
        "mean_platoon_time_s":
            round(sum(v["platoon_time_s"] for v in agents) /
                  max(1, sum(v["platoon_coordinations"] for v in agents)), 3) if agents else None,
        "slots_given_up": sum(v["slots_given_up"] for v in agents),
        "crossings_decided_together": sum(v.get("crossings_decided_together", 0) for v in agents),
        # Refused by the protocol invariants (docs/ARCHITECTURE.md): not from the crossroad's
        # owner, stale, impossible; and, at the owners, ACKs and releases of no current round.
        "orders_rejected": sum(v.get("orders_rejected", 0) for v in agents),
        "slot_tables_rejected": sum(v.get("slot_tables_rejected", 0) for v in agents),
        "heartbeats_rejected": sum(v.get("heartbeats_rejected", 0) for v in agents),
        "owner_heartbeats_rejected": sum(o.get("heartbeats_rejected", 0) for o in owners),
        "owner_rejected": sum(o.get("rejected", 0) for o in owners),
        "orders": sum(o["orders"] for o in owners),
        "acks": sum(o["acks"] for o in owners),
        "ack_timeouts": sum(o["ack_timeouts"] for o in owners),
        "order_ack_round_trip_s_median": percentile(rt, 0.5),
        "messages": messages,
        "exit_codes": {name: code for name, code in codes.items() if code != 0},
        "timed_out": timed_out,
        "interrupted": interrupted,
        "missing_results": n - len(vehicles),
        "started_unix_s": t_start,
        "epoch_unix_s": epoch,  # sim time 0
        "stopped_unix_s": t_end,  # every process stopped
        "out_dir": str(out),
    }
    summary["success"] = (not timed_out and not interrupted and summary["arrived"] == summary["agents"]
                          and summary["collisions"] == 0 and summary["missing_results"] == 0
                          and summary["static_collisions"] == 0
                          and summary["vehicles_unobserved"] == [])
    return summary


def print_table(s, out):
    rows = [
        ("vendor", f"{s['vendor']} ({', '.join(s['vendors_used'])})"),
        ("map", s["map"]),
        ("vehicles (agents + dynamic)", f"{s['vehicles']} ({s['agents']} + {s['dynamic_obstacles']})"),
        ("infrastructure processes", f"{s['infrastructure_processes']}" +
         (f" + {s['standby_owners']} standby" if s["standby_owners"] else "") +
         (f" ({s['crossroads_taken_over']} crossroads taken over, {s['crossroads_given_up']} given up)"
          if s["crossroads_taken_over"] or s["crossroads_given_up"] else "")),
        ("processes started", s["processes_started"]),
        ("agents arrived", f"{s['arrived']}/{s['agents']}"),
        ("dynamic obstacles arrived", f"{s['arrived_dynamic']}/{s['dynamic_obstacles']}"),
        ("collisions", s["collisions"]),
        ("cars ahead found inside the stopping distance", s["leaders_found_late"]),
        ("silent cars kept where they stood (an owner heard them)", s["silent_cars_kept"]),
        ("crossroad regions entered undecided (stop line run)", s["stop_lines_run"]),
        ("writers renewed (unheard by an owner) / participants rejoined",
         f"{s['writers_renewed']} / {s['rejoins']}"),
        ("lane exits on streets / held before one", f"{s['lane_exits']} / {s['lane_exit_waits']}"),
        ("static obstacles / collisions with them",
         f"{s['static_obstacles']} / {s['static_collisions']}"),
        ("closed lanes / replans / goals cut off",
         f"{s['closed_lanes']} / {s['replans']} / {len(s['goals_cut_off'])}"),
        ("dodges: started / done / dropped / put off",
         f"{s['dodges']} / {s['dodges_completed']} / {s['dodges_aborted']} / {s['dodges_deferred']}"),
        ("escape solves failed / median / p99 ms",
         f"{s['escape_failures']} / {s['escape_plan_ms_median']} / {s['escape_plan_ms_p99']}"),
        ("departed vehicles the observer never heard",
         len(s["vehicles_unobserved"]) if s["vehicles_unobserved"] is not None else "no observer result"),
        ("sim time / wall time", f"{s['sim_time_s']:.1f} s / {s['wall_time_s']:.1f} s"),
        ("real-time factor", f"{s['real_time_factor']} (deadline misses {s['control_deadline_miss_pct']} %)"),
        ("mean / max delay vs free flow", f"{s['mean_delay_pct']} % / {s['max_delay_pct']} %"),
        ("possible conflicts", s["possible_conflicts"]),
        ("crossroad coordinations / agent", f"{s['crossroad_coordinations_per_agent']} "
                                            f"(mean {s['mean_crossroad_coordination_s']} s, max {s['max_crossroad_coordination_s']} s)"),
        ("platoon coordinations / agent", f"{s['platoon_coordinations_per_agent']} "
                                          f"(mean {s['mean_platoon_time_s']} s, merges {s['platoon_merges']})"),
        ("agents: none / crossroad / platoon / both",
         f"{s['agents_no_coordination']} / {s['agents_crossroad_only']} / {s['agents_platoon_only']} / {s['agents_both']}"),
        ("orders / ACKs / ACK timeouts", f"{s['orders']} / {s['acks']} / {s['ack_timeouts']}"),
        ("slots given back / crossings decided together",
         f"{s['slots_given_up']} / {s['crossings_decided_together']}"),
        ("rejected: orders / slot tables / at owners",
         f"{s['orders_rejected']} / {s['slot_tables_rejected']} / {s['owner_rejected']}"),
    ]
    sent = sum(m.get("sent", 0) for m in s["messages"].values())
    delivered = sum(m.get("delivered", 0) for m in s["messages"].values())
    dropped = sum(m.get("dropped", 0) for m in s["messages"].values())
    rows.append(("messages sent / delivered / dropped", f"{sent} / {delivered} / {dropped}"))
    if s["exit_codes"]:
        rows.append(("non-zero exits", ", ".join(f"{k}={v}" for k, v in sorted(s["exit_codes"].items()))))
    if s["timed_out"]:
        rows.append(("TIMED OUT", "fleet.timeout_s reached"))
    width = max(len(r[0]) for r in rows)
    print(f"coopnav fleet run: {'OK' if s['success'] else 'FAILED'}   ({out})")
    for k, v in rows:
        print(f"  {k:<{width}}  {v}")
