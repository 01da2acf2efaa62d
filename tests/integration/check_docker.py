#!/usr/bin/env python3
"""check_docker.py: checks of docker/ that need no Docker engine (used by test_docker.sh).

  check_docker.py compose SRC          compose.yaml and docker/hosts agree: one service per
                                       participant, image, command, CYCLONEDDS_URI, volume,
                                       peers by service name, a depends_on chain after setup
  check_docker.py dockerfile SRC BIN   Dockerfile lint: named stages on debian:12, every COPY
                                       source in the build context, runtime stage without a
                                       compiler, runtime packages cover every library of BIN
  check_docker.py configs SRC RUNDIR PRINTED
                                       the launcher's per-service LAN configurations (written
                                       with --hosts docker/hosts --print, output PRINTED):
                                       peers, interface, settings, and the printed commands
                                       are the compose services' commands: the run's lineup,
                                       which the service registry decides
                                       (services/runtime/cfs_service_registry.h), is exactly
                                       the compose services
  check_docker.py commands SRC         the services in start order, one line each:
                                       NAME<TAB>CYCLONEDDS_URI<TAB>ARGS (tab-separated)
Exits 1 with one line per problem."""
import fnmatch
import glob
import os
import re
import shlex
import subprocess
import sys
import xml.etree.ElementTree as ET

try:
    import yaml
except ImportError:
    sys.exit("check_docker.py: python3-yaml is missing (./cfsim installs it)")

PROBLEMS = []
OUT = "/out"
IMAGE_HOSTS = "/opt/cfsim/docker/hosts"
NS = {"c": "https://cdds.io/config"}


def problem(text):
    PROBLEMS.append(text)


def finish():
    for p in PROBLEMS:
        print("check_docker.py: " + p)
    sys.exit(1 if PROBLEMS else 0)


def load_compose(src):
    with open(os.path.join(src, "docker", "compose.yaml")) as f:
        return yaml.safe_load(f)


def compose_roles(src):
    """The participants compose runs: every service but the one-shot setup, in file order.
    `configs` checks them against the lineup the launcher prints (the registry's)."""
    return [name for name in (load_compose(src).get("services") or {}) if name != "setup"]


def load_hosts(path):
    """docker/hosts: name address participants [interface], '#' comments."""
    hosts = []
    with open(path) as f:
        for line in f:
            words = line.split("#", 1)[0].split()
            if words:
                hosts.append(words)
    return hosts


def expected_command(svc):
    scn = OUT + "/scenario.yaml"
    if svc == "timemaster":
        return ["cfsim-timemaster", "--scenario", scn, "--summary", OUT + "/summary.json"]
    cmd = ["cfsim-" + svc, "--scenario", scn, "--name", svc]
    if svc == "recorder":
        cmd += ["--log", OUT + "/run.cbor"]
    return cmd


def start_order(services):
    """Services after setup, each started after the one it depends on: must be one chain."""
    roles = [name for name in services if name != "setup"]
    after = {}
    for name in roles:
        deps = [d for d in (services.get(name, {}).get("depends_on") or {}) if d != "setup"]
        if len(deps) > 1:
            problem(f"service {name} depends on several services {deps}; the start order must be a chain")
        after[name] = deps[0] if deps else None
    firsts = [n for n in roles if after[n] is None]
    if len(firsts) != 1:
        problem(f"the start order must have one first service, has {firsts}")
        return roles
    order = firsts
    while len(order) < len(roles):
        nxt = [n for n in roles if after[n] == order[-1]]
        if len(nxt) != 1:
            problem(f"after {order[-1]} the chain continues with {nxt} (expected exactly one)")
            return roles
        order.append(nxt[0])
    return order


def check_compose(src):
    c = load_compose(src)
    services = c.get("services") or {}
    roles = compose_roles(src)
    # Debian 12's docker-compose 1.29 refuses keys of the Compose spec it predates
    for key in sorted(set(c) - {"services", "volumes", "networks", "configs", "secrets", "version"}):
        if not key.startswith("x-"):
            problem(f"top-level '{key}:' is refused by docker-compose 1.29 (Debian 12)")
    if "setup" not in services or "timemaster" not in roles or "recorder" not in roles:
        problem(f"services are {sorted(services)}, expected setup, timemaster, recorder and the lineup's")
    volumes = c.get("volumes") or {}
    for name, s in services.items():
        if s.get("image") != "cfsim:local":
            problem(f"service {name}: image {s.get('image')!r}, expected 'cfsim:local'")
        build = s.get("build") or {}
        ctx = os.path.normpath(os.path.join(src, "docker", build.get("context", "")))
        if ctx != os.path.normpath(src) or not os.path.isfile(os.path.join(ctx, build.get("dockerfile", ""))):
            problem(f"service {name}: build {build} is not the repository root with docker/Dockerfile")
        mounts = s.get("volumes") or []
        vol = [m.split(":")[0] for m in mounts if m.split(":")[1:2] == [OUT]]
        if len(vol) != 1 or vol[0] not in volumes:
            problem(f"service {name}: no named volume mounted at {OUT} (mounts {mounts})")
        if not isinstance(s.get("command"), list) or not s["command"]:
            problem(f"service {name}: no command")
    setup = services.get("setup", {})
    cmd = setup.get("command") or []
    want = ["--out", OUT, "--hosts", IMAGE_HOSTS, "--print"]
    if cmd[:1] != ["cfsim-launch"] or cmd[2:] != want:
        problem(f"setup: command {cmd}, expected cfsim-launch SCENARIO {' '.join(want)}")
    for name in roles:
        s = services.get(name)
        if s is None:
            continue
        env = s.get("environment") or {}
        if isinstance(env, list):
            env = dict(e.split("=", 1) for e in env)
        uri = f"file://{OUT}/cyclonedds-{name}.xml"
        if env.get("CYCLONEDDS_URI") != uri:
            problem(f"service {name}: CYCLONEDDS_URI {env.get('CYCLONEDDS_URI')!r}, expected {uri!r}")
        if s.get("command") != expected_command(name):
            problem(f"service {name}: command {s.get('command')}, expected {expected_command(name)}")
        dep = (s.get("depends_on") or {}).get("setup") or {}
        if dep.get("condition") != "service_completed_successfully":
            problem(f"service {name}: does not wait for setup to complete successfully")
    start_order(services)
    # docker/hosts: every service a host, reached by its service name
    hosts = load_hosts(os.path.join(src, "docker", "hosts"))
    by_name = {h[0]: h for h in hosts}
    if sorted(by_name) != sorted(roles) or len(hosts) != len(roles):
        problem(f"docker/hosts lists hosts {[h[0] for h in hosts]}, expected one per service {roles}")
    for name, h in by_name.items():
        if h[1:3] != [name, name] or h[3:] != ["auto"]:
            problem(f"docker/hosts: {' '.join(h)}: expected '{name} {name} {name} auto' (peer by service name)")


def dockerfile_stages(path):
    """[(name, base, [instructions])] with continuation lines joined."""
    stages = []
    text = open(path).read()
    text = re.sub(r"\\\n", " ", text)
    for line in text.splitlines():
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        word, _, rest = line.partition(" ")
        word = word.upper()
        if word == "FROM":
            m = re.match(r"(\S+)\s+AS\s+(\S+)$", rest.strip(), re.I)
            if not m:
                problem(f"Dockerfile: unnamed stage: FROM {rest}")
                stages.append((None, rest.strip(), []))
            else:
                stages.append((m.group(2), m.group(1), []))
        elif stages:
            stages[-1][2].append((word, rest.strip()))
        else:
            problem(f"Dockerfile: {word} before the first FROM")
    return stages


def apt_packages(run):
    m = re.search(r"apt-get install ((?:\s*-\S+)*)\s+(.*?)(?:&&|$)", run)
    return m.group(2).split() if m else []


def ignored(rel, patterns):
    return any(fnmatch.fnmatch(rel, p) or fnmatch.fnmatch(rel.split("/")[0], p) for p in patterns)


def package_closure(pkgs):
    out = subprocess.run(["apt-cache", "depends", "--recurse", "--no-recommends", "--no-suggests",
                          "--no-conflicts", "--no-breaks", "--no-replaces", "--no-enhances"] + pkgs,
                         capture_output=True, text=True)
    if out.returncode != 0:
        problem(f"apt-cache depends failed: {out.stderr.strip()}")
    return {l.strip() for l in out.stdout.splitlines() if not l.startswith(" ")}


def check_dockerfile(src, bindir):
    path = os.path.join(src, "docker", "Dockerfile")
    stages = dockerfile_stages(path)
    names = [s[0] for s in stages]
    if names != ["build", "runtime"]:
        problem(f"Dockerfile stages {names}, expected ['build', 'runtime'] (multi-stage)")
    for name, base, _ in stages:
        if base != "debian:12":
            problem(f"Dockerfile stage {name}: base {base}, expected debian:12")
    ignore_file = path + ".dockerignore"
    patterns = [l.strip().rstrip("/") for l in open(ignore_file) if l.strip() and not l.startswith("#")] \
        if os.path.exists(ignore_file) else []
    with open(os.path.join(src, "cfsim")) as f:
        m = re.search(r"PACKAGES=\((.*?)\)", f.read(), re.S)
    driver_packages = set(m.group(1).split()) if m else set()
    copied_to = {}
    for i, (name, _, instructions) in enumerate(stages):
        workdir = "/"
        pkgs = []
        for word, rest in instructions:
            if word == "WORKDIR":
                workdir = rest
                copied_to.setdefault(name, {})["WORKDIR"] = rest
            elif word == "RUN":
                pkgs += apt_packages(rest)
            elif word == "COPY":
                args = shlex.split(rest)
                flags = [a for a in args if a.startswith("--")]
                paths = [a for a in args if not a.startswith("--")]
                sources, dest = paths[:-1], paths[-1]
                if not dest.startswith("/"):
                    dest = os.path.join(workdir, dest)
                copied_to.setdefault(name, {})[dest.rstrip("/") or "/"] = sources
                frm = [f.split("=", 1)[1] for f in flags if f.startswith("--from=")]
                if frm:
                    if frm[0] not in names[:i]:
                        problem(f"Dockerfile: COPY --from={frm[0]} names no earlier stage")
                    continue
                for s in sources:
                    hits = glob.glob(os.path.join(src, s))
                    if not hits:
                        problem(f"Dockerfile stage {name}: COPY source {s} does not exist in the build context")
                    for h in hits:
                        if ignored(os.path.relpath(h, src), patterns):
                            problem(f"Dockerfile stage {name}: COPY source {s} is excluded by {ignore_file}")
        policy = subprocess.run(["apt-cache", "policy"] + pkgs, capture_output=True, text=True).stdout
        candidates = dict(re.findall(r"^(\S+):\n(?:  .*\n)*?  Candidate: (\S+)", policy, re.M))
        for p in pkgs:
            if candidates.get(p, "(none)") == "(none)":
                problem(f"Dockerfile stage {name}: no Debian package {p}")
        if name == "build":
            extra = set(pkgs) - driver_packages
            if extra:
                problem(f"Dockerfile build stage installs {sorted(extra)}, not in ./cfsim PACKAGES")
        if name == "runtime":
            tools = [p for p in pkgs if p.endswith("-dev") or p in ("build-essential", "gcc", "g++", "cmake", "cyclonedds-tools")]
            if tools:
                problem(f"Dockerfile runtime stage installs build tools {tools}")
            closure = package_closure(pkgs)
            progs = glob.glob(os.path.join(bindir, "cfsim-*"))
            out = subprocess.run(["ldd"] + progs, capture_output=True, text=True).stdout
            libs = {os.path.realpath(l) for l in re.findall(r"=> (/\S+)", out)}
            owners = subprocess.run(["dpkg", "-S"] + sorted(libs), capture_output=True, text=True)
            needed = {l.split(":")[0] for l in owners.stdout.splitlines() if ": " in l}
            missing = sorted(p for p in needed if p not in closure and p != "libc6")
            if missing:
                problem(f"Dockerfile runtime stage: the programs need {missing}, not installed (nor a dependency)")
            if not needed:
                problem(f"no program of {bindir} has a library owned by a package (ldd/dpkg failed?)")
    # the compiled-in source path of the build stage must hold qos/ in the runtime image
    source_dir = copied_to.get("build", {}).get("WORKDIR", "")
    runtime = copied_to.get("runtime", {})
    if source_dir + "/qos" not in runtime:
        problem(f"runtime stage: no COPY to {source_dir}/qos (the launcher reads its templates there)")
    with open(path) as f:
        env = re.search(r"CFSIM_SCENARIO_DIR=(\S+)", f.read())
    if not env or env.group(1) not in runtime:
        problem("runtime stage: CFSIM_SCENARIO_DIR does not name a directory the stage copies")
    if IMAGE_HOSTS not in runtime:
        problem(f"runtime stage: no COPY to {IMAGE_HOSTS} (compose's setup reads it)")
    for svc in compose_roles(src) + ["launch"]:
        if not os.access(os.path.join(bindir, "cfsim-" + svc), os.X_OK):
            problem(f"compose runs cfsim-{svc}, which the build does not produce in {bindir}")


def internal_settings(path):
    """The Internal section, but for the writer history the launcher sizes per run."""
    internal = ET.parse(path).getroot().find("c:Domain/c:Internal", NS)
    if internal is None:
        return None
    for e in internal.iter("{%s}WhcHighInit" % NS["c"]):
        e.text = "sized per run"
    return ET.tostring(internal)


def check_configs(src, rundir):
    roles = compose_roles(src)
    loopback = internal_settings(os.path.join(src, "qos", "loopback.xml.in"))
    if loopback is None:
        problem("qos/loopback.xml.in has no Internal section")
    for name in roles:
        path = os.path.join(rundir, f"cyclonedds-{name}.xml")
        if not os.path.exists(path):
            problem(f"the launcher wrote no {path}")
            continue
        root = ET.parse(path).getroot()
        peers = [p.get("address") for p in root.findall("c:Domain/c:Discovery/c:Peers/c:Peer", NS)]
        if sorted(peers) != sorted(roles):
            problem(f"{path}: peers {peers}, expected every service name")
        iface = root.find("c:Domain/c:General/c:Interfaces/c:NetworkInterface", NS)
        if iface is None or iface.attrib != {"autodetermine": "true"}:
            problem(f"{path}: interface {None if iface is None else iface.attrib}, expected autodetermine")
        if root.findtext("c:Domain/c:General/c:AllowMulticast", None, NS) != "false":
            problem(f"{path}: multicast not disabled")
        tag = root.findtext("c:Domain/c:Discovery/c:Tag", "", NS)
        if not tag.startswith("cfsim-"):
            problem(f"{path}: discovery tag {tag!r}")
        if internal_settings(path) != loopback:
            problem(f"{path}: Internal settings differ from qos/loopback.xml.in")


def check_printed(src, rundir, printed):
    """The commands `cfsim-launch --hosts docker/hosts --print` printed per host are the
    compose services' (programs by name, the run directory as /out, no --run-id)."""
    services = load_compose(src)["services"]
    roles = compose_roles(src)
    host, seen = None, set()
    for line in open(printed):
        if line.startswith("# host "):
            host = line.split()[2]
            continue
        if line.startswith("#") or not line.strip():
            continue
        words = shlex.split(line.replace(rundir, OUT))
        if words[:2] != ["cd", OUT] or words[2] != "&&" or "exec" not in words:
            problem(f"printed command of host {host} has an unexpected form: {line.strip()}")
            continue
        uri = words[3].split("=", 1)[1] if words[3].startswith("CYCLONEDDS_URI=") else None
        args = words[words.index("exec") + 1:]
        args[0] = os.path.basename(args[0])
        if "--run-id" in args:
            i = args.index("--run-id")
            del args[i:i + 2]
        s = services.get(host, {})
        want_uri = (s.get("environment") or {}).get("CYCLONEDDS_URI")
        if args != s.get("command") or uri != want_uri:
            problem(f"host {host}: the launcher prints {uri} {args}, compose runs {want_uri} {s.get('command')}")
        seen.add(host)
    if seen != set(roles):
        problem(f"the launcher printed commands for {sorted(seen)} (the run's lineup), "
                f"docker/compose.yaml runs {sorted(roles)}: a service of the registry without "
                f"its compose service and docker/hosts line, or one too many")


def print_commands(src):
    services = load_compose(src)["services"]
    for name in start_order(services):
        env = services[name].get("environment") or {}
        print("\t".join([name, env.get("CYCLONEDDS_URI", "")] + services[name]["command"]))


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    what, src = sys.argv[1], sys.argv[2]
    if what == "compose":
        check_compose(src)
    elif what == "dockerfile" and len(sys.argv) == 4:
        check_dockerfile(src, sys.argv[3])
    elif what == "configs" and len(sys.argv) == 5:
        check_configs(src, sys.argv[3])
        check_printed(src, sys.argv[3], sys.argv[4])
    elif what == "commands":
        print_commands(src)
    else:
        sys.exit(__doc__)
    finish()


if __name__ == "__main__":
    main()
