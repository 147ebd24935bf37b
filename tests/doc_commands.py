#!/usr/bin/env python3
"""Runs every command that the README and the user guide show, so that each works as written.

    python3 tests/doc_commands.py --quadloop target/release/quadloop
    python3 tests/doc_commands.py --quadloop target/release/quadloop --list     # runs nothing

`launch/tests/doc_commands.rs` runs it from `cargo test`. Standard library only.

What it runs: every command line of the ```sh blocks of the pages in PAGES, from the
repository root, in page order. Blank lines and lines that start with `#` are not commands;
a line that ends in `\\` goes on on the next line. A trailing `# comment` is the reader's and
is dropped.

How a command is made fit for a test, always the same way:

- The binary: `cargo run --release -p launch --`, `target/release/quadloop`,
  `./target/release/quadloop` and a bare leading `quadloop` become the `--quadloop` binary.
- Leading `NAME=VALUE` words set the environment; `$NAME` and `${NAME}` are expanded from
  it, `$PWD` being the repository root.
- Placeholders: the docs write a file the reader supplies in angle brackets, `<my.toml>`
  (docs/cli.md says so; in a command a placeholder is never a redirection). Each placeholder
  of PLACEHOLDERS is filled in with a small file or run directory this script makes under its
  temporary directory; any other is a failure, so a new one must be added there.
- Outputs: a relative `--out X` points into the temporary directory, and a later word of the
  same page that is X, or starts with `X/`, names that place too (`--out shard1`, then
  `test merge shard1 …`). A `sim`, `run`, `tune`, `test`, `bench transport` or `report` of
  several runs without `--out` gets one there, so nothing is written into the checkout but
  `target/py-venv`.
- Time: a `run` in real time (no `--clock lockstep`) and a `bench transport` fly
  `--duration 1` whatever they say (a `run --replay-timing` flies its recording's); a `sim` or lockstep `run` without `--duration` flies 2 s;
  `tune` gets `--particles 4 --iterations 2` instead of its swarm.
- The Python venv: before the first command that names `target/py-venv`, `examples/python/`
  or `<my_controller.toml>`, `examples/python/venv.sh` makes `target/py-venv` from
  `examples/python/requirements.txt` if it is missing or stale, as the tests do.

What it skips, and says why:

- a command with the trailing marker `# not run by tests: REASON`;
- a command that SKIP_RULES names (cargo's own builds, tests and benchmarks, and the
  benchmarks under `bench/`);
- a command whose exit code says the host could not keep the loop's time: 3 from `run`,
  `test` or `bench` (no verdict), 1 from `host check` (unfit). It counts as skipped, and says so,
  and so does a later command that reads its run directory (a replay of it).

It prints each command it runs (as run, with its page and line) and each it skips with why;
at the end the first command that failed, with its file:line and the tail of its output, and
then `N passed, M failed, K skipped`. Exit code 0 only when none failed.
"""

import argparse
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

# The guide's pages whose ```sh blocks are run, in this order.
PAGES = [
    "README.md",
    "docs/running.md",
    "docs/faults.md",
    "docs/tuning.md",
    "docs/results.md",
    "docs/cli.md",
    "docs/controller-interface.md",
    "docs/test-suites.md",
    "docs/replay.md",
]

# Commands skipped by their start, with the reason printed.
SKIP_RULES = [
    ("cargo test", "cargo's tests: the test that runs this script is one of them"),
    ("cargo bench", "a benchmark, minutes long"),
    ("cargo build", "a build: this script tests the binary it is given"),
    ("cargo install", "installs into the user's ~/.cargo/bin"),
    ("bench/", "a benchmark under bench/, minutes to hours"),
    ("python3 bench/", "a benchmark under bench/, minutes to hours"),
    ("bash bench/", "a benchmark under bench/, minutes to hours"),
]

def host_said_unfit(argv, code):
    """Whether `code` from `argv` is the host's verdict on itself, not a failure."""
    words = [a for a in argv if not a.startswith("-")]
    if code == 3 and any(w in ("run", "test", "bench") for w in words):
        return True
    return code == 1 and "host" in words and "check" in words


MARKER = re.compile(r"#\s*not run by tests:\s*(.*)$")
BINARY_PREFIXES = [
    "cargo run --release -p launch --",
    "./target/release/quadloop",
    "target/release/quadloop",
    "quadloop",
]
# The placeholders the docs write (`<my.toml>`), and what fills each in.
PLACEHOLDERS = {
    "my.toml": "a scenario: scenarios/exp1.toml",
    "my-faults.toml": "a scenario with a fault plan: exp1 with the controller killed at 1 s",
    "my-suite.toml": "a suite of two short cases, one lockstep tagged `faults`, one sim",
    "campaign.toml": "the same suite",
    "my_controller.toml": "a launch file of the Python PD example, its python3 the venv's",
    "run-dir": "a run directory: 1 s of exp1 in lockstep",
    "run-dir-a": "another such run directory",
    "run-dir-b": "another such run directory",
}
# Flags whose value is a file or directory an earlier command may have written.
PATH_FLAGS = {"--weights", "--launch", "--check", "--replay-timing"}
# Subcommands that write a default directory under runs/ unless given --out.
WRITERS = {"sim", "run", "tune", "test", "bench"}
TAIL_LINES = 30
TIMEOUT_S = 600


def sh_blocks(page):
    """(line number, command) of every command line of the ```sh blocks of `page`."""
    lines = (ROOT / page).read_text().split("\n")
    commands, inside, pending, start = [], False, "", 0
    for number, line in enumerate(lines, 1):
        stripped = line.strip()
        if not inside:
            inside = stripped == "```sh"
            continue
        if stripped.startswith("```"):
            inside = False
            continue
        if not pending and (not stripped or stripped.startswith("#")):
            continue
        if not pending:
            start = number
        if stripped.endswith("\\"):
            pending += stripped[:-1] + " "
            continue
        commands.append((start, pending + stripped))
        pending = ""
    return commands


class Placeholders:
    """The files that fill in `<…>` placeholders, made on first use."""

    def __init__(self, tmp, quadloop, venv, dry):
        self.tmp, self.quadloop, self.venv, self.dry, self.made = tmp, quadloop, venv, dry, {}

    def exp1(self, extra=""):
        return (ROOT / "scenarios/exp1.toml").read_text() + extra

    def get(self, name):
        """The path that fills in `<name>`, made on first use; None for an unknown name."""
        if name not in PLACEHOLDERS:
            return None
        if name not in self.made:
            make = {
                "my.toml": lambda p: p.write_text(self.exp1()),
                "my-faults.toml": lambda p: p.write_text(
                    self.exp1(
                        '\n[[faults]]\nkind = "kill"\nprocess = "controller"\nat = 1.0\n'
                        "restart_after = 0.0\n"
                    )
                ),
                "my-suite.toml": self.suite,
                "campaign.toml": self.suite,
                "my_controller.toml": self.launch_file,
                "run-dir": self.run_dir,
                "run-dir-a": self.run_dir,
                "run-dir-b": self.run_dir,
            }[name]
            path = self.tmp / "placeholders" / name
            path.parent.mkdir(parents=True, exist_ok=True)
            if not self.dry:
                make(path)
            self.made[name] = path
        return str(self.made[name])

    def suite(self, path):
        path.write_text(
            """[suite]
name = "docs-example"

[[case]]
name = "exp1-killed"
scenario = "exp1"
clock = "lockstep"
duration = 2.0
tags = ["faults"]
[[case.faults]]
kind = "kill"
process = "controller"
at = 1.0
restart_after = 0.0

[[case]]
name = "exp1-sim"
scenario = "exp1"
duration = 2.0
[[case.expect]]
metric = "metrics.rms_error.z"
max = 0.1
"""
        )

    def launch_file(self, path):
        self.venv()
        python = ROOT / "target/py-venv/bin/python3"
        path.write_text(
            f"""[controller]
command = [{str(python)!r}, "pd_controller.py"]
cwd = {str(ROOT / "examples/python")!r}
ready_timeout = 5.0
""".replace("'", '"')
        )

    def run_dir(self, path):
        """A finished lockstep run, 1 s of Exp. 1, with its latency figures."""
        o = subprocess.run(
            [self.quadloop, "run", "exp1", "--clock", "lockstep", "--duration", "1",
             "--no-plots", "--out", str(path)],
            cwd=ROOT, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT, text=True, timeout=TIMEOUT_S,
        )
        if o.returncode != 0:
            raise RuntimeError(f"could not make a run directory for a placeholder:\n{o.stdout}")


def flag_value(argv, flag):
    for i, a in enumerate(argv):
        if a == flag and i + 1 < len(argv):
            return i + 1
        if a.startswith(flag + "="):
            return i
    return None


def set_flag(argv, flag, value):
    """Sets `flag value`, replacing the value given."""
    i = flag_value(argv, flag)
    if i is None:
        argv += [flag, value]
    elif argv[i].startswith(flag + "="):
        argv[i] = f"{flag}={value}"
    else:
        argv[i] = value


class Command:
    def __init__(self, page, line, text):
        self.page, self.line, self.text = page, line, text
        self.where = f"{page}:{line}"


def prepare(cmd, quadloop, placeholders, outs, tmp, counter):
    """(environment, the assignments as shown, argv) to run `cmd` with, or a string: why it
    is skipped. Raises ValueError for a placeholder that PLACEHOLDERS lacks."""
    text = cmd.text
    m = MARKER.search(text)
    if m:
        return f"marked: {m.group(1).strip()}"
    words = shlex.split(text, comments=True)
    env = dict(os.environ)
    env["PWD"] = str(ROOT)
    assignments = []
    while words and re.match(r"^[A-Za-z_][A-Za-z0-9_]*=", words[0]):
        assignments.append(words.pop(0))
        name, value = assignments[-1].split("=", 1)
        env[name] = expand(value, env)
    env_shown = [shlex.quote(expand(a, {**env, "PATH": "$PATH"})) for a in assignments]
    rest = " ".join(words)
    for prefix, why in SKIP_RULES:
        if rest == prefix or rest.startswith(prefix if prefix.endswith("/") else prefix + " "):
            return why
    cargo_run = BINARY_PREFIXES[0]
    if rest.startswith("cargo ") and not (rest == cargo_run or rest.startswith(cargo_run + " ")):
        return ("a cargo command other than `cargo run --release -p launch --`: this script "
                "tests the binary it is given")
    if not words:
        return "no command"
    argv = [expand(w, env) for w in words]
    # the binary
    for prefix in BINARY_PREFIXES:
        n = len(prefix.split())
        if argv[:n] == prefix.split():
            argv = [quadloop] + argv[n:]
            break
    # placeholders
    for i, a in enumerate(argv):
        for name in re.findall(r"<([^<>]+)>", a):
            path = placeholders.get(name)
            if path is None:
                raise ValueError(f"no file for the placeholder <{name}>")
            a = a.replace(f"<{name}>", path)
        argv[i] = a
    if argv[0] != quadloop:
        return env, env_shown, argv
    args = argv[1:]
    if any(a in ("--help", "-h", "--version", "-V", "help") for a in args):
        return env, env_shown, argv
    sub = args[0] if args else ""
    # outputs of earlier commands of this page, then this one's --out
    for i, a in enumerate(args):
        before = args[i - 1] if i else ""
        if before.startswith("-") and before not in PATH_FLAGS:
            continue  # the value of a flag that names no file (`--keep all`)
        for name, place in outs.items():
            if a == name or a.startswith(name.rstrip("/") + "/"):
                args[i] = place + a[len(name.rstrip("/")):]
    i = flag_value(args, "--out")
    if i is not None and not os.path.isabs(args[i]):
        name = args[i]
        place = str(tmp / "out" / Path(cmd.page).stem / name.rstrip("/"))
        outs[name] = place
        args[i] = place
    several_runs = sub == "report" and len([a for a in args[1:] if not a.startswith("-")]) > 1
    listing = sub == "test" and "--list" in args
    merge = sub == "test" and len(args) > 1 and args[1] == "merge"
    if i is None and (sub in WRITERS and not listing and not merge or several_runs):
        counter[0] += 1
        args += ["--out", str(tmp / "out" / Path(cmd.page).stem / f"auto-{counter[0]}")]
    # time
    clock = flag_value(args, "--clock")
    lockstep = clock is not None and args[clock] == "lockstep"
    replay = flag_value(args, "--replay-timing") is not None
    if replay:
        pass  # a replay flies its recording's duration, and refuses one of its own
    elif sub == "run" and not lockstep:
        set_flag(args, "--duration", "1")
    elif sub == "bench":
        set_flag(args, "--duration", "1")
    elif sub in ("run", "sim") and flag_value(args, "--duration") is None:
        args += ["--duration", "2"]
    elif sub == "tune":
        set_flag(args, "--particles", "4")
        set_flag(args, "--iterations", "2")
    return env, env_shown, [quadloop] + args


def expand(word, env):
    return re.sub(
        r"\$\{([A-Za-z_][A-Za-z0-9_]*)\}|\$([A-Za-z_][A-Za-z0-9_]*)",
        lambda m: env.get(m.group(1) or m.group(2), ""),
        word,
    )


def needs_venv(text):
    return "target/py-venv" in text or "examples/python/" in text or "<my_controller.toml>" in text


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quadloop", required=True, help="the quadloop binary to run")
    parser.add_argument("--list", action="store_true", help="print the commands; run none")
    parser.add_argument("--only", help="run only the commands whose text contains this")
    parser.add_argument("--fail-fast", action="store_true", help="stop at the first failure")
    opts = parser.parse_args()
    quadloop = str(Path(opts.quadloop).resolve())
    if not os.access(quadloop, os.X_OK):
        sys.exit(f"doc_commands: {opts.quadloop}: not an executable")

    venv_made = []

    def venv():
        if not venv_made:
            print("== examples/python/venv.sh (the Python examples' venv)", flush=True)
            o = subprocess.run([str(ROOT / "examples/python/venv.sh")], cwd=ROOT,
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            if o.returncode != 0:
                raise RuntimeError(f"examples/python/venv.sh failed:\n{o.stdout}")
            venv_made.append(True)

    tmp = Path(tempfile.mkdtemp(prefix="quadloop-doc-commands-"))
    placeholders = Placeholders(tmp, quadloop, venv, opts.list)
    passed, failed, skipped, first = 0, 0, 0, None
    started = time.monotonic()
    try:
        for page in PAGES:
            outs, counter, unfit_places = {}, [0], []
            for line, text in sh_blocks(page):
                cmd = Command(page, line, text)
                if opts.only and opts.only not in text:
                    continue
                try:
                    if needs_venv(text) and not opts.list:
                        venv()
                    prepared = prepare(cmd, quadloop, placeholders, outs, tmp, counter)
                except (ValueError, RuntimeError) as e:
                    prepared = None
                    error = str(e)
                if isinstance(prepared, str):
                    skipped += 1
                    print(f"-- skip {cmd.where}: {text}\n   because: {prepared}", flush=True)
                    continue
                if prepared is None:
                    failed += 1
                    print(f"!! FAILED {cmd.where}: {text}\n{error}", flush=True)
                    first = first or (cmd, error)
                    if opts.fail_fast:
                        break
                    continue
                env, env_shown, argv = prepared
                if any(a.startswith(p) for a in argv[1:] for p in unfit_places):
                    # a replay of a run the host left without a verdict: none here either
                    skipped += 1
                    print(f"-- skip {cmd.where}: {text}\n   because: it reads a run that was "
                          f"inconclusive on this host", flush=True)
                    continue
                shown = " ".join(env_shown + [shlex.quote(a) for a in argv])
                print(f"== run {cmd.where}: {text}\n   as: {shown}", flush=True)
                if opts.list:
                    continue
                t0 = time.monotonic()
                try:
                    o = subprocess.run(argv, cwd=ROOT, env=env, stdin=subprocess.DEVNULL,
                                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                       text=True, errors="replace", timeout=TIMEOUT_S)
                    code, output = o.returncode, o.stdout
                except subprocess.TimeoutExpired as e:
                    code, output = f"timeout after {TIMEOUT_S} s", e.stdout or ""
                    if isinstance(output, bytes):
                        output = output.decode(errors="replace")
                except OSError as e:
                    code, output = f"cannot start: {e}", ""
                wall = time.monotonic() - t0
                if code == 0:
                    passed += 1
                    print(f"   ok ({wall:.1f} s)", flush=True)
                elif host_said_unfit(argv, code):
                    # no verdict on the docs: the host could not keep the loop's time
                    skipped += 1
                    out = flag_value(argv, "--out")
                    if out is not None:
                        unfit_places.append(argv[out])
                    last = output.rstrip().split("\n")[-1] if output.strip() else ""
                    print(f"-- inconclusive {cmd.where} (exit {code}: this host is unfit for "
                          f"real time, docs/design.md \"The host on trial\"): {last}", flush=True)
                else:
                    failed += 1
                    tail = "\n".join(output.rstrip().split("\n")[-TAIL_LINES:])
                    print(f"!! FAILED {cmd.where} (exit {code}, {wall:.1f} s):\n{tail}", flush=True)
                    first = first or (cmd, f"exit {code}; the last lines of its output:\n{tail}")
                    if opts.fail_fast:
                        break
            if first and opts.fail_fast:
                break
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    if first:
        cmd, why = first
        print(f"\nthe first command that failed: {cmd.where}: {cmd.text}\n{why}")
    total = time.monotonic() - started
    print(f"{passed} passed, {failed} failed, {skipped} skipped ({total:.0f} s)")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
