"""cfsim.fakecf: a cfsim-fakecf (the Crazyflie stand-in, CRTP over UDP) on a free loopback port.

    with FakeCrazyflie(["--scenario", "policy/hover", "--max-seconds", "60"],
                       output="fakecf.log") as fake:
        ... fly through fake.uri (udp://127.0.0.1:PORT), e.g. run.crazyflie_uri=<fake.uri>

stop() (and leaving the with block) gives it wait_s to end by itself (--max-seconds, or the
linger after its link closed), then stops it by its PID; only the process this started."""
import os
import socket
import subprocess

from . import client

HOST = "127.0.0.1"


def free_udp_port(host=HOST):
    """A UDP port on host that nothing holds now (the kernel's pick)."""
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        s.bind((host, 0))
        return s.getsockname()[1]
    finally:
        s.close()


class FakeCrazyflie:
    """One cfsim-fakecf process listening on udp://127.0.0.1:<free port>.

    args: its other arguments; program: the binary (default: cfsim-fakecf in
    cfsim.client.default_bin_dir()); output: a file name for its stdout and stderr, or
    subprocess.PIPE (its stderr then reads as text from .process.stderr), or None (discarded)."""

    def __init__(self, args=(), program=None, output=None, wait_s=5.0):
        self.port = free_udp_port()
        self.uri = "udp://%s:%d" % (HOST, self.port)
        self.wait_s = wait_s
        program = program or os.path.join(client.default_bin_dir(), "cfsim-fakecf")
        self._log = open(output, "w") if isinstance(output, str) else None
        if self._log is not None:
            streams = {"stdout": self._log, "stderr": subprocess.STDOUT}
        elif output == subprocess.PIPE:
            streams = {"stdout": subprocess.DEVNULL, "stderr": subprocess.PIPE, "text": True}
        else:
            streams = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
        try:
            self.process = subprocess.Popen([program, "--listen", self.uri] + list(args),
                                            **streams)
        except OSError:
            if self._log is not None:
                self._log.close()
            raise

    def stop(self):
        """Lets it end by itself within wait_s, else terminates it (by PID); its exit status."""
        p = self.process
        try:
            p.wait(self.wait_s)
        except subprocess.TimeoutExpired:
            p.terminate()
            try:
                p.wait(5)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        if self._log is not None:
            self._log.close()
            self._log = None
        return p.returncode

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.stop()
        return False
