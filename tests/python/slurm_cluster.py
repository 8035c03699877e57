"""A real single-node Slurm cluster on 127.0.0.1 for the farm tests: Debian's munged,
slurmctld and slurmd, with their own key, config, state, spool and logs in a temporary folder
and free ports, started by `start()` and all stopped by `stop()` (also after a failure).

Cgroups stay off (proctrack/linuxproc, task/none) so it runs in a container; nothing outside
the folder is touched, and `env` (SLURM_CONF) points the client commands at it.
"""

import os
import shutil
import socket
import subprocess
import time
from pathlib import Path

NODE = "plenillum-node"
DAEMONS = ("munged", "slurmctld", "slurmd", "sbatch", "squeue")


def missing_programs():
    return [p for p in DAEMONS if shutil.which(p) is None and not os.path.exists(f"/usr/sbin/{p}")]


def _program(name):
    return shutil.which(name) or f"/usr/sbin/{name}"


def _free_ports(count):
    socks = [socket.socket() for _ in range(count)]
    try:
        for s in socks:
            s.bind(("127.0.0.1", 0))
        return [s.getsockname()[1] for s in socks]
    finally:
        for s in socks:
            s.close()


def _slurm_conf(root, munge_socket, ports, cpus):
    return f"""# Written by tests/python/slurm_cluster.py: one node on 127.0.0.1, no cgroups.
ClusterName=plenillumtest
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort={ports[0]}
SlurmdPort={ports[1]}
AuthType=auth/munge
AuthInfo=socket={munge_socket}
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation={root}/state
SlurmdSpoolDir={root}/spool
SlurmctldPidFile={root}/run/slurmctld.pid
SlurmdPidFile={root}/run/slurmd.pid
SlurmctldLogFile={root}/log/slurmctld.log
SlurmdLogFile={root}/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
SwitchType=switch/none
ReturnToService=2
KillWait=5
NodeName={NODE} NodeAddr=127.0.0.1 NodeHostname={socket.gethostname()} CPUs={cpus} RealMemory=1000 State=UNKNOWN
PartitionName=test Nodes={NODE} Default=YES MaxTime=INFINITE State=UP
"""


class SlurmCluster:
    def __init__(self, root, cpus=2):
        self.root = Path(root)
        self.cpus = cpus
        self.env = dict(os.environ, SLURM_CONF=str(self.root / "slurm.conf"))
        self._pid_files = []

    def start(self, timeout=30):
        r = self.root
        for d in ("munge-key", "munge-run", "state", "spool", "run", "log"):
            (r / d).mkdir(parents=True, exist_ok=True)
        os.chmod(r / "munge-key", 0o700)
        key = r / "munge-key" / "munge.key"
        key.write_bytes(os.urandom(1024))
        os.chmod(key, 0o400)
        sock = r / "munge-run" / "munge.socket"
        # -f: munged refuses a key folder it considers insecure (a temp dir) unless forced.
        self._run([_program("munged"), "-f", f"--key-file={key}", f"--socket={sock}",
                   f"--pid-file={r}/run/munged.pid", f"--log-file={r}/log/munged.log",
                   f"--seed-file={r}/run/munged.seed"])
        self._pid_files.append(r / "run" / "munged.pid")
        (r / "slurm.conf").write_text(_slurm_conf(r, sock, _free_ports(2), self.cpus))
        conf = str(r / "slurm.conf")
        self._run([_program("slurmctld"), "-f", conf])
        self._pid_files.append(r / "run" / "slurmctld.pid")
        self._run([_program("slurmd"), "-f", conf, "-N", NODE])
        self._pid_files.append(r / "run" / "slurmd.pid")
        self._wait_for_idle_node(timeout)

    def _run(self, argv):
        p = subprocess.run(argv, capture_output=True, text=True, env=self.env, timeout=30)
        if p.returncode != 0:
            raise RuntimeError(f"{' '.join(argv)} failed ({p.returncode}): {p.stderr}\n"
                               f"{self.logs()}")

    def _wait_for_idle_node(self, timeout):
        deadline = time.time() + timeout
        state = ""
        while time.time() < deadline:
            p = subprocess.run(["sinfo", "-h", "-N", "-o", "%T"], capture_output=True,
                               text=True, env=self.env)
            state = p.stdout.strip()
            if state == "idle":
                return
            time.sleep(0.3)
        raise RuntimeError(f"the Slurm node is not idle after {timeout} s (sinfo: {state!r})\n"
                           f"{self.logs()}")

    def logs(self):
        out = []
        for f in sorted((self.root / "log").glob("*.log")):
            lines = f.read_text(errors="replace").splitlines()[-15:]
            out.append(f"== {f}\n" + "\n".join(lines))
        return "\n".join(out)

    def stop(self):
        """Stops every daemon started (slurmd, slurmctld, munged), even half-started ones,
        after withdrawing the jobs still queued or running (their processes end with them)."""
        if len(self._pid_files) == 3:
            subprocess.run(["scancel", f"--user={os.getuid()}"], env=self.env,
                           capture_output=True, timeout=30)
            for _ in range(100):
                p = subprocess.run(["squeue", "-h"], env=self.env, capture_output=True, text=True)
                if p.returncode != 0 or not p.stdout.strip():
                    break
                time.sleep(0.1)
        for pid_file in reversed(self._pid_files):
            try:
                pid = int(pid_file.read_text().split()[0])
            except (OSError, ValueError, IndexError):
                continue
            try:
                os.kill(pid, 15)
            except ProcessLookupError:
                continue
            for _ in range(100):
                try:
                    os.kill(pid, 0)
                except ProcessLookupError:
                    break
                time.sleep(0.05)
            else:
                os.kill(pid, 9)
        self._pid_files = []
