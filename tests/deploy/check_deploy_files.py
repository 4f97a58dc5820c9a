"""Checks the deployment files in deploy/systemd and deploy/k8s.

Usage: check_deploy_files.py SOURCE_DIR [BIN_DIR]

systemd units and the workers' CURVE drop-in are parsed as INI-like files
(sections, keys, the values the deployment relies on); Kubernetes manifests
with PyYAML (kinds, the master's ReadWriteOnce volume claim, restart
policies, resources, the command lines, the CURVE Secrets). CURVE key files
must have keygen's names (master.key, master.pub, worker.key, worker.pub or a
workers/ folder) and secret volumes mode 0400 or 0600. With BIN_DIR, every
--option on a command line, and in the example environment files, must be
one the binary accepts. Prints one line per problem; exit status 1 if any.
"""

import os
import re
import shlex
import subprocess
import sys

import yaml

problems = []


def problem(where, text):
    problems.append(f"{where}: {text}")


# --- options the binaries accept --------------------------------------------------

HELP = {}


def accepted_options(bin_dir, binary, subcommand):
    key = (binary, subcommand)
    if key not in HELP:
        out = subprocess.run([os.path.join(bin_dir, binary), subcommand, "--help"],
                             capture_output=True, text=True, check=False)
        HELP[key] = set(re.findall(r"(--[a-z][a-z0-9-]*)", out.stdout + out.stderr))
    return HELP[key]


def check_options(where, words, bin_dir):
    """words: a command line; checks ercs-master run / ercs-worker serve options."""
    if not bin_dir:
        return
    for i, w in enumerate(words):
        base = os.path.basename(w)
        if base in ("ercs-master", "ercs-worker") and i + 1 < len(words):
            sub = words[i + 1]
            have = accepted_options(bin_dir, base, sub)
            for opt in words[i + 2:]:
                if not opt.startswith("--") or opt in ("&", "\\"):
                    continue
                name = opt.split("=", 1)[0]
                if name not in have:
                    problem(where, f"{base} {sub} does not accept {name}")


# --- CURVE key files: keygen's names --------------------------------------------------

# option -> the file names it may point at (ercs-master keygen --out DIR/master
# and --out DIR/worker; the allow-list is worker.pub or a folder workers/)
KEY_NAMES = {
    ("ercs-master", "--curve-secret-key"): ("master.key",),
    ("ercs-master", "--curve-allow"): ("worker.pub", "workers", "workers/"),
    ("ercs-worker", "--curve-server-key"): ("master.pub",),
    ("ercs-worker", "--curve-secret-key"): ("worker.key",),
}


def check_curve(where, words, binary, required):
    """The CURVE options of a command line name keygen's files; with
    required, both of the binary's CURVE options are there."""
    i = next((n for n, w in enumerate(words) if os.path.basename(w) == binary), None)
    if i is None:
        problem(where, f"no {binary} command line")
        return {}
    opts = {}
    for opt, value in zip(words[i:], words[i + 1:]):
        if (binary, opt) in KEY_NAMES:
            opts[opt] = value
    for (b, opt), names in KEY_NAMES.items():
        if b != binary:
            continue
        if opt not in opts:
            if required:
                problem(where, f"{binary} has no {opt}")
            continue
        value = opts[opt]
        name = value.rstrip("/").rsplit("/", 1)[-1] + ("/" if value.endswith("/") else "")
        if name not in names:
            problem(where, f"{opt} {value}: want a file named {' or '.join(names)} (ercs-master keygen's names)")
    return opts


def check_env_example(path, binary, subcommand, bin_dir):
    """Every --option in an example environment file (comments included:
    they show the CURVE settings) is one the binary accepts, and the CURVE
    options name keygen's files."""
    with open(path, encoding="utf-8") as f:
        text = f.read()
    if re.search(r"in progress", text, re.I):
        problem(path, "still says 'in progress'")
    if bin_dir:
        have = accepted_options(bin_dir, binary, subcommand)
        # (lines with `ercs-master keygen` show another subcommand)
        options = "\n".join(line for line in text.splitlines() if "keygen" not in line)
        for name in sorted(set(re.findall(r"(?<![\w-])(--[a-z][a-z0-9-]*)", options))):
            if name not in have:
                problem(path, f"{binary} {subcommand} does not accept {name}")
    for line in text.splitlines():
        words = shlex.split(line.lstrip("# "), comments=False) if "--curve-" in line else []
        if words:
            check_curve(path, [binary] + [w.split("=", 1)[-1] for w in words], binary, required=False)


# --- systemd ------------------------------------------------------------------------

def parse_unit(path):
    """Returns {section: {key: [values]}}; reports syntax problems."""
    sections = {}
    current = None
    with open(path, encoding="utf-8") as f:
        for n, raw in enumerate(f, 1):
            line = raw.rstrip("\n")
            if not line.strip() or line.lstrip().startswith(("#", ";")):
                continue
            m = re.fullmatch(r"\[([A-Za-z]+)\]", line.strip())
            if m:
                current = sections.setdefault(m.group(1), {})
                continue
            m = re.fullmatch(r"([A-Za-z][A-Za-z0-9]*)=(.*)", line)
            if not m:
                problem(f"{path}:{n}", f"not 'Key=value' or '[Section]': {line!r}")
                continue
            if current is None:
                problem(f"{path}:{n}", "a key before any [Section]")
                continue
            current.setdefault(m.group(1), []).append(m.group(2))
    return sections


def one(unit, section, key):
    values = unit.get(section, {}).get(key, [])
    return values[-1] if values else None


def check_unit(path, binary, subcommand, bin_dir):
    unit = parse_unit(path)
    for section in ("Unit", "Service", "Install"):
        if section not in unit:
            problem(path, f"no [{section}] section")
    if not one(unit, "Unit", "Description"):
        problem(path, "no Description=")
    exec_start = one(unit, "Service", "ExecStart")
    if not exec_start:
        problem(path, "no ExecStart=")
        return unit
    words = shlex.split(exec_start)
    if os.path.basename(words[0]) != binary or words[1:2] != [subcommand]:
        problem(path, f"ExecStart does not run '{binary} {subcommand}': {exec_start}")
    check_options(path, words, bin_dir)
    expected = {
        "KillSignal": "SIGTERM",
        "NoNewPrivileges": "yes",
        "ProtectSystem": "strict",
        "PrivateTmp": "yes",
    }
    for key, value in expected.items():
        if one(unit, "Service", key) != value:
            problem(path, f"[Service] {key}= is {one(unit, 'Service', key)!r}, want {value!r}")
    env_files = unit.get("Service", {}).get("EnvironmentFile", [])
    if not env_files:
        problem(path, "no EnvironmentFile=")
    # every ${VAR} or $VAR of ExecStart comes from an EnvironmentFile, whose
    # example in deploy/systemd must define it
    used = set(re.findall(r"\$\{?([A-Z_][A-Z0-9_]*)\}?", exec_start))
    example = os.path.join(os.path.dirname(path), os.path.basename(env_files[0]).replace(".env", ".env.example")) \
        if env_files else None
    if example:
        if not os.path.exists(example):
            problem(path, f"no example environment file {example}")
        else:
            with open(example, encoding="utf-8") as f:
                defined = set(re.findall(r"^([A-Z_][A-Z0-9_]*)=", f.read(), re.M))
            for var in sorted(used - defined):
                problem(path, f"ExecStart uses ${var}, which {os.path.basename(example)} does not set")
    if one(unit, "Install", "WantedBy") is None:
        problem(path, "no [Install] WantedBy=")
    return unit


def check_systemd(src, bin_dir):
    d = os.path.join(src, "deploy", "systemd")
    master = check_unit(os.path.join(d, "ercs-master.service"), "ercs-master", "run", bin_dir)
    if not one(master, "Service", "StateDirectory"):
        problem("ercs-master.service", "no StateDirectory= for the database")
    if "130" not in (one(master, "Service", "SuccessExitStatus") or ""):
        problem("ercs-master.service", "SuccessExitStatus= must include 130 (stopped by SIGTERM, resumable)")
    worker = check_unit(os.path.join(d, "ercs-worker@.service"), "ercs-worker", "serve", bin_dir)
    if one(worker, "Service", "Restart") != "always":
        problem("ercs-worker@.service", "Restart= must be 'always'")
    if "%i" not in (one(worker, "Unit", "Description") or ""):
        problem("ercs-worker@.service", "a template's Description= should name the instance (%i)")
    check_env_example(os.path.join(d, "master.env.example"), "ercs-master", "run", bin_dir)
    check_env_example(os.path.join(d, "worker.env.example"), "ercs-worker", "serve", bin_dir)

    # the workers' CURVE drop-in: a static user that can own the key files,
    # ExecStart reset and replaced by one with both CURVE options
    path = os.path.join(d, "ercs-worker-curve.conf")
    dropin = parse_unit(path)
    if set(dropin) != {"Service"}:
        problem(path, f"a drop-in with sections {sorted(dropin)}, want only [Service]")
    if one(dropin, "Service", "DynamicUser") != "no" or one(dropin, "Service", "User") != "ercs":
        problem(path, "want DynamicUser=no and User=ercs (a dynamic user cannot own worker.key)")
    starts = dropin.get("Service", {}).get("ExecStart", [])
    if len(starts) != 2 or starts[0] != "":
        problem(path, "want 'ExecStart=' (reset) then one ExecStart=")
    elif starts:
        words = shlex.split(starts[-1])
        if os.path.basename(words[0]) != "ercs-worker" or words[1:2] != ["serve"]:
            problem(path, f"ExecStart does not run 'ercs-worker serve': {starts[-1]}")
        check_options(path, words, bin_dir)
        check_curve(path, words, "ercs-worker", required=True)
        base = shlex.split(one(worker, "Service", "ExecStart") or "")
        missing = [w for w in base if w.startswith(("--", "$", "${")) and w not in words]
        if missing:
            problem(path, f"ExecStart drops {missing} of the unit's command line")
    for unit in ("ercs-master.service", "ercs-worker@.service", "ercs-worker-curve.conf"):
        with open(os.path.join(d, unit), encoding="utf-8") as f:
            if re.search(r"in progress", f.read(), re.I):
                problem(unit, "still says 'in progress'")


# --- Kubernetes -------------------------------------------------------------------------

def load_yaml(path):
    with open(path, encoding="utf-8") as f:
        docs = [d for d in yaml.safe_load_all(f) if d is not None]
    for d in docs:
        for key in ("apiVersion", "kind", "metadata"):
            if key not in d:
                problem(path, f"a document without {key}")
    return docs


def by_kind(docs, kind, path):
    found = [d for d in docs if d.get("kind") == kind]
    if len(found) != 1:
        problem(path, f"want exactly one {kind}, found {len(found)}")
        return None
    return found[0]


def container_words(container):
    """The command line of a container; of a `sh -c SCRIPT`, the words of the
    script's first (logical) line that runs an ercs binary."""
    words = list(container.get("command", [])) + list(container.get("args", []))
    if words[:2] in (["/bin/sh", "-c"], ["sh", "-c"]) and len(words) >= 3:
        for line in words[2].replace("\\\n", " ").splitlines():
            if "ercs-" in line:
                return shlex.split(line, comments=True)
        return []
    return words


def check_pod(path, spec, what):
    pod = spec["template"]["spec"]
    if pod.get("restartPolicy") != "Always":
        problem(path, f"{what}: restartPolicy is {pod.get('restartPolicy')!r}, want 'Always'")
    for c in pod.get("containers", []):
        res = c.get("resources", {})
        for kind in ("requests", "limits"):
            if "cpu" not in res.get(kind, {}) or "memory" not in res.get(kind, {}):
                problem(path, f"{what}: container {c.get('name')} has no {kind} for cpu and memory")
        sc = c.get("securityContext", {})
        if sc.get("allowPrivilegeEscalation") is not False:
            problem(path, f"{what}: container {c.get('name')} allows privilege escalation")
    # every volume mounted is declared (or is a claim template)
    declared = {v["name"] for v in pod.get("volumes", [])}
    declared |= {t["metadata"]["name"] for t in spec.get("volumeClaimTemplates", [])}
    for c in pod.get("containers", []) + pod.get("initContainers", []):
        for m in c.get("volumeMounts", []):
            if m["name"] not in declared:
                problem(path, f"{what}: container {c.get('name')} mounts undeclared volume {m['name']}")
    labels = spec["template"]["metadata"].get("labels", {})
    for k, v in spec["selector"]["matchLabels"].items():
        if labels.get(k) != v:
            problem(path, f"{what}: selector {k}={v} does not match the pod labels")
    # CURVE Secrets: mounted read-only, mode 0400 or 0600 (ercs binaries refuse
    # group- or other-readable secret keys). With an fsGroup the kubelet adds
    # group read, so the binaries must not read a secret key straight from one.
    secrets = {v["name"]: v for v in pod.get("volumes", []) if "secret" in v}
    for name, v in secrets.items():
        mode = v["secret"].get("defaultMode")
        if mode not in (0o400, 0o600):
            problem(path, f"{what}: secret volume {name} has defaultMode "
                    f"{oct(mode) if isinstance(mode, int) else mode}, want 0400 (or 0600)")
        for item in v["secret"].get("items", []):
            if item.get("mode", mode) not in (0o400, 0o600):
                problem(path, f"{what}: secret volume {name} item {item.get('key')} is not mode 0400 or 0600")
    for c in pod.get("containers", []) + pod.get("initContainers", []):
        for m in c.get("volumeMounts", []):
            if m["name"] in secrets and m.get("readOnly") is not True:
                problem(path, f"{what}: container {c.get('name')} mounts secret {m['name']} writable")
        words = container_words(c)
        secret_dirs = [m["mountPath"].rstrip("/") + "/" for m in c.get("volumeMounts", []) if m["name"] in secrets]
        mount_dirs = [m["mountPath"].rstrip("/") + "/" for m in c.get("volumeMounts", [])]
        for opt, value in zip(words, words[1:]):
            if opt.startswith("--curve-") and not any(value.startswith(md) for md in mount_dirs):
                problem(path, f"{what}: {opt} {value} is on no volume container {c.get('name')} mounts")
            if opt == "--curve-secret-key" and pod.get("securityContext", {}).get("fsGroup") is not None and \
                    any(value.startswith(sd) for sd in secret_dirs):
                problem(path, f"{what}: {opt} {value} is on a secret volume, group-readable under fsGroup")
    return pod


def opts_loopback(words):
    """True when the command line binds loopback (CURVE not required)."""
    bind = dict(zip(words, words[1:])).get("--bind", "tcp://127.0.0.1:5555")
    return re.match(r"tcp://(127\.|localhost:|\[::1\]:)", bind) is not None


def check_k8s(src, bin_dir):
    d = os.path.join(src, "deploy", "k8s")
    path = os.path.join(d, "ercs-master.yaml")
    docs = load_yaml(path)
    for manifest in ("ercs-master.yaml", "ercs-workers.yaml", "Dockerfile"):
        with open(os.path.join(d, manifest), encoding="utf-8") as f:
            if re.search(r"in progress", f.read(), re.I):
                problem(manifest, "still says 'in progress'")
    service = by_kind(docs, "Service", path)
    sts = by_kind(docs, "StatefulSet", path)
    if not service or not sts:
        return
    ports = [p.get("port") for p in service["spec"].get("ports", [])]
    if 5555 not in ports:
        problem(path, f"the Service does not expose port 5555 (ports {ports})")
    spec = sts["spec"]
    if spec.get("replicas") != 1:
        problem(path, "the master StatefulSet must have replicas: 1 (one writer per database)")
    if spec.get("serviceName") != service["metadata"]["name"]:
        problem(path, "the StatefulSet's serviceName is not the Service")
    labels = spec["template"]["metadata"].get("labels", {})
    for k, v in service["spec"].get("selector", {}).items():
        if labels.get(k) != v:
            problem(path, f"the Service selector {k}={v} does not match the master pod")
    claims = spec.get("volumeClaimTemplates", [])
    if len(claims) != 1:
        problem(path, f"want one volumeClaimTemplate, found {len(claims)}")
        return
    if claims[0]["spec"].get("accessModes") != ["ReadWriteOnce"]:
        problem(path, f"the volume claim's accessModes are {claims[0]['spec'].get('accessModes')}, want [ReadWriteOnce]")
    pod = check_pod(path, spec, "master")
    master = [c for c in pod["containers"] if "ercs-master" in container_words(c)]
    if len(master) != 1:
        problem(path, "no container runs ercs-master")
        return
    words = container_words(master[0])
    i = words.index("ercs-master")
    if words[i + 1:i + 2] != ["run"]:
        problem(path, "the master container does not run 'ercs-master run'")
    check_options(path, words[i:], bin_dir)
    check_curve(path, words, "ercs-master", required=not opts_loopback(words))
    opts = dict(zip(words[i:], words[i + 1:]))
    mounts = {m["name"]: m["mountPath"] for m in master[0].get("volumeMounts", [])}
    claim_path = mounts.get(claims[0]["metadata"]["name"])
    if not claim_path or not opts.get("--db", "").startswith(claim_path.rstrip("/") + "/"):
        problem(path, f"--db {opts.get('--db')} is not on the claimed volume (mounted at {claim_path})")
    if not opts.get("--bind", "").endswith(":5555"):
        problem(path, f"--bind {opts.get('--bind')} is not port 5555")
    if not any(p.get("containerPort") == 5555 for p in master[0].get("ports", [])):
        problem(path, "the master container does not declare containerPort 5555")

    path = os.path.join(d, "ercs-workers.yaml")
    docs = load_yaml(path)
    dep = by_kind(docs, "Deployment", path)
    if not dep:
        return
    if not isinstance(dep["spec"].get("replicas"), int) or dep["spec"]["replicas"] < 1:
        problem(path, "the worker Deployment needs replicas >= 1")
    pod = check_pod(path, dep["spec"], "workers")
    workers = [c for c in pod["containers"] if "ercs-worker" in container_words(c)]
    if len(workers) != 1:
        problem(path, "no container runs ercs-worker")
        return
    words = container_words(workers[0])
    i = words.index("ercs-worker")
    if words[i + 1:i + 2] != ["serve"]:
        problem(path, "the worker container does not run 'ercs-worker serve'")
    check_options(path, words[i:], bin_dir)
    check_curve(path, words, "ercs-worker", required=True)
    opts = dict(zip(words[i:], words[i + 1:]))
    want = f"tcp://{service['metadata']['name']}:5555"
    if opts.get("--connect") != want:
        problem(path, f"workers connect to {opts.get('--connect')}, want {want} (the master's Service)")


def main():
    if len(sys.argv) not in (2, 3):
        print(__doc__)
        return 2
    src = sys.argv[1]
    bin_dir = sys.argv[2] if len(sys.argv) == 3 else None
    check_systemd(src, bin_dir)
    check_k8s(src, bin_dir)
    for p in problems:
        print("problem:", p)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
