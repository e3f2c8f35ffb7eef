"""A throwaway single-node SLURM cluster on this machine, for tests (root only).

`LocalSlurm(root).start()` writes a munge key, slurm.conf and an `srun` wrapper under `root`, starts
munged, slurmctld and slurmd in the foreground as child processes (so they can be stopped by their
own process ids, nothing else), and waits until the node is idle. Every path and port is private to
`root`: nothing under /etc, /run or /var is written, and the machine's own services are untouched.
Clients (sbatch, squeue, srun) find the cluster through the SLURM_CONF variable in `env()`.

`CannotStart` means the cluster could not be brought up here (no apt-get, no root, a daemon that
exits or a node that never becomes idle); its message carries the daemon's own log lines.
"""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import time
from pathlib import Path

PACKAGES = ["slurm-wlm", "munge"]
NEEDED = ["munged", "slurmctld", "slurmd", "sbatch", "squeue", "sinfo", "scontrol", "srun"]


class CannotStart(RuntimeError):
    """The cluster cannot run on this machine; the message says why."""


def _which_all() -> list[str]:
    return [name for name in NEEDED if shutil.which(name) is None]


def ensure_installed(timeout: int = 900) -> None:
    """Install Debian's slurm-wlm and munge with apt-get when any daemon or client is missing."""
    if not _which_all():
        return
    if os.geteuid() != 0:
        raise CannotStart(f"SLURM is not installed ({', '.join(_which_all())} missing) and this is not root")
    if shutil.which("apt-get") is None:
        raise CannotStart(f"SLURM is not installed ({', '.join(_which_all())} missing) and apt-get is unavailable")
    env = {**os.environ, "DEBIAN_FRONTEND": "noninteractive"}
    steps = [["apt-get", "update", "-qq"], ["apt-get", "install", "-y", "-q", "--no-install-recommends", *PACKAGES]]
    for cmd in steps:
        done = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=timeout)
        if done.returncode != 0:
            raise CannotStart(f"`{' '.join(cmd)}` failed ({done.returncode}): {(done.stderr or done.stdout)[-2000:]}")
    if _which_all():
        raise CannotStart(f"after apt-get install {' '.join(PACKAGES)}, still missing: {', '.join(_which_all())}")


def _free_ports(n: int) -> list[int]:
    socks = []
    try:
        for _ in range(n):
            s = socket.socket()
            s.bind(("127.0.0.1", 0))
            socks.append(s)
        return [s.getsockname()[1] for s in socks]
    finally:
        for s in socks:
            s.close()


def node_hardware() -> dict[str, str]:
    """What `slurmd -C` reports for this machine (CPUs, sockets, cores, threads, RealMemory)."""
    out = subprocess.run(["slurmd", "-C"], capture_output=True, text=True, timeout=60)
    if out.returncode != 0:
        raise CannotStart(f"`slurmd -C` failed ({out.returncode}): {out.stderr.strip()}")
    first = out.stdout.splitlines()[0]
    fields = dict(item.split("=", 1) for item in first.split() if "=" in item)
    fields.pop("NodeName", None)
    return fields


class LocalSlurm:
    """munged + slurmctld + slurmd for one node (this host), partition `debug`, state under `root`."""

    def __init__(self, root: Path, partition: str = "debug"):
        self.root = Path(root)
        self.partition = partition
        self.host = socket.gethostname().split(".")[0]
        self.conf = self.root / "etc" / "slurm.conf"
        self.munge_socket = self.root / "munge" / "munge.socket"
        self.procs: dict[str, subprocess.Popen] = {}
        self.logs = {
            "munged": self.root / "log" / "munged.log",
            "slurmctld": self.root / "log" / "slurmctld.log",
            "slurmd": self.root / "log" / "slurmd.log",
        }

    # -- configuration -------------------------------------------------------------------------------
    def env(self) -> dict[str, str]:
        """SLURM_CONF for the clients, and bin/ (the srun wrapper, see write_config) first on PATH."""
        return {"SLURM_CONF": str(self.conf), "PATH": f"{self.root / 'bin'}{os.pathsep}{os.environ.get('PATH', '')}"}

    def write_config(self) -> None:
        for sub in ("bin", "etc", "log", "state", f"spool/slurmd-{self.host}", "run", "munge", "munge/lib"):
            (self.root / sub).mkdir(parents=True, exist_ok=True)
        os.chmod(self.root / "munge", 0o700)
        key = self.root / "munge" / "munge.key"
        key.write_bytes(os.urandom(1024))
        os.chmod(key, 0o600)
        hw = node_hardware()
        ctld_port, slurmd_port = _free_ports(2)
        node = " ".join(f"{k}={v}" for k, v in hw.items() if k != "UpTime")
        r = self.root
        self.conf.write_text(
            f"""# Written by tests/helpers/slurm_cluster.py: a single-node test cluster, nothing shared with the host.
ClusterName=xmodaltest
SlurmctldHost={self.host}(127.0.0.1)
SlurmctldPort={ctld_port}
SlurmdPort={slurmd_port}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket={self.munge_socket}
StateSaveLocation={r}/state
SlurmdSpoolDir={r}/spool/slurmd-%n
SlurmctldPidFile={r}/run/slurmctld.pid
SlurmdPidFile={r}/run/slurmd-%n.pid
SlurmctldLogFile={self.logs["slurmctld"]}
SlurmdLogFile={self.logs["slurmd"]}
SlurmctldDebug=info
MailProg=/bin/true
SlurmdDebug=info
# No cgroups, no accounting daemon: processes are tracked by /proc, status comes from squeue.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
ReturnToService=2
# Finished jobs stay visible to `squeue --states=all` for 10 minutes (the plugin's status poll).
MinJobAge=600
KillWait=10
InactiveLimit=0
Waittime=0
NodeName={self.host} NodeAddr=127.0.0.1 {node} State=UNKNOWN
PartitionName={self.partition} Nodes={self.host} Default=YES MaxTime=INFINITE State=UP
"""
        )
        # Inside each job, snakemake-executor-plugin-slurm-jobstep drops every SLURM_* variable but the
        # job's ids before it calls `srun`, SLURM_CONF included; srun then looks for /etc/slurm/slurm.conf
        # and /run/slurm/conf/slurm.conf, finds neither and fails ("srun: fatal: Could not establish a
        # configuration source"). A real cluster has its config there; this one must not write /etc or
        # /run, so an `srun` wrapper first on PATH puts SLURM_CONF back.
        real_srun = shutil.which("srun")
        wrapper = self.root / "bin" / "srun"
        wrapper.write_text(f'#!/bin/sh\nSLURM_CONF={self.conf} exec {real_srun} "$@"\n')
        os.chmod(wrapper, 0o755)

    # -- daemons -------------------------------------------------------------------------------------
    def _spawn(self, name: str, cmd: list[str]) -> None:
        out = open(self.root / "log" / f"{name}.stdout", "w")
        self.procs[name] = subprocess.Popen(
            cmd, stdout=out, stderr=subprocess.STDOUT, env={**os.environ, **self.env()}, start_new_session=True
        )
        out.close()

    def _tail(self, name: str, lines: int = 25) -> str:
        text = []
        for path in (self.logs.get(name), self.root / "log" / f"{name}.stdout"):
            if path and path.exists():
                text += path.read_text(errors="replace").splitlines()[-lines:]
        return "\n".join(text)

    def _check_alive(self, name: str) -> None:
        proc = self.procs[name]
        if proc.poll() is not None:
            raise CannotStart(f"{name} exited with status {proc.returncode}; its log ends:\n{self._tail(name)}")

    def _wait(self, what: str, test, timeout: float, names: list[str]) -> None:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            for name in names:
                self._check_alive(name)
            if test():
                return
            time.sleep(0.5)
        logs = "\n".join(f"--- {n}:\n{self._tail(n)}" for n in names)
        raise CannotStart(f"timed out after {timeout:.0f} s waiting for {what}\n{logs}")

    def _run(self, *cmd: str) -> subprocess.CompletedProcess:
        return subprocess.run(cmd, capture_output=True, text=True, env={**os.environ, **self.env()}, timeout=30)

    def node_state(self) -> str:
        out = self._run("sinfo", "--noheader", "-N", "-o", "%T", "-n", self.host)
        return out.stdout.strip().lower() if out.returncode == 0 else ""

    def start(self, timeout: float = 60) -> LocalSlurm:
        if os.geteuid() != 0:
            raise CannotStart("slurmd must run as root (to launch jobs as their user); this is not root")
        ensure_installed()
        self.write_config()
        m = self.root / "munge"
        self._spawn(
            "munged",
            [
                "munged",
                "--foreground",
                "--force",
                f"--socket={self.munge_socket}",
                f"--key-file={m / 'munge.key'}",
                f"--pid-file={m / 'munged.pid'}",
                f"--seed-file={m / 'lib' / 'munged.seed'}",
                f"--log-file={self.logs['munged']}",
            ],
        )
        self._wait("the munge socket", self.munge_socket.exists, timeout, ["munged"])
        self._spawn("slurmctld", ["slurmctld", "-D", "-c", "-i", "-f", str(self.conf)])
        self._wait(
            "slurmctld to answer",
            lambda: self._run("scontrol", "ping").stdout.count("UP") > 0,
            timeout,
            ["munged", "slurmctld"],
        )
        self._spawn("slurmd", ["slurmd", "-D", "-f", str(self.conf), "-N", self.host])
        self._wait(
            "the node to become idle",
            lambda: self.node_state().startswith("idle"),
            timeout,
            ["munged", "slurmctld", "slurmd"],
        )
        return self

    def smoke(self, timeout: float = 60) -> None:
        """One srun through the whole chain (ctld, slurmd, slurmstepd): proves jobs can run."""
        out = subprocess.run(
            ["srun", "-N1", "-n1", "-t", "1", "-p", self.partition, "echo", "slurm-ok"],
            capture_output=True,
            text=True,
            env={**os.environ, **self.env()},
            timeout=timeout,
        )
        if out.returncode != 0 or "slurm-ok" not in out.stdout:
            raise CannotStart(
                f"a one-line srun failed ({out.returncode}): {out.stderr.strip()}\n--- slurmd:\n{self._tail('slurmd')}"
            )

    def stop(self) -> None:
        """SIGTERM each daemon this object started (by its pid), then SIGKILL what is left."""
        if "slurmctld" in self.procs and self.procs["slurmctld"].poll() is None:
            # cancel any leftover jobs while the controller is still up, so slurmstepd processes end too
            try:
                self._run("scancel", "--full", "--user", "root", "-p", self.partition)
            except (OSError, subprocess.SubprocessError):
                pass
        for name in ("slurmd", "slurmctld", "munged"):
            proc = self.procs.get(name)
            if proc is None or proc.poll() is not None:
                continue
            proc.send_signal(signal.SIGTERM)
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait(timeout=10)

    def __enter__(self) -> LocalSlurm:
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()
