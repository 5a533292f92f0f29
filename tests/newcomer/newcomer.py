#!/usr/bin/env python3
"""A newcomer's first hour, as a test (ctest newcomer/docs, label "newcomer"): follows the
README and docs/tutorial.md from a fresh clone and checks that what they show is what
the commands print, so the docs cannot drift from what works.

    newcomer.py --source REPO --build BUILD --cxx CXX --compiled LIB --include-dirs DIRS
                [--python PY] [--work DIR]

1. A fresh clone: `git clone REPO` (the committed state: uncommitted edits are not
   tested; without git, the source tree itself). The shipped data must be in it.
2. README, "Set-up": the two commands (`cmake --workflow --preset demo`, `... test`)
   are there; the clone configures with the demo preset; the demo preset's build
   targets include the ase program, so the path the docs use,
   `build/demo/examples/cli/ase`, is what a newcomer has after the first command.
   The two workflows are NOT run again here (CI runs the test workflow just before):
   the commands below run the test workflow's build of the same program, BUILD's
   examples/cli/ase, wherever the docs say build/demo/examples/cli/ase, and the
   Python module of BUILD/python where they say `pip install`.
3. README, "A first program": compiled against the clone's headers and the compiled library
   (LIB), run; the numbers of its closing comment must be what it prints.
4. Every other `sh` block of the README and of docs/tutorial.md (sections whose title
   says "Optional" excepted) runs in the clone and must exit with 0; a `text` block
   right after it lists lines its output must contain; a `json` block after a command
   writing `-o FILE` holds numbers that FILE must contain (to the printed digits).
   A `cpp` block with `int main` is compiled and run, a `python` block run with the
   module; the `text` block right after it is the output it must print.
Exit code 0 when everything agrees, 1 with a list of differences otherwise."""

import argparse
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile

failures = []


def fail(msg):
    failures.append(msg)
    print("FAIL: " + msg, flush=True)


def run(cmd, cwd, env=None, timeout=900):
    p = subprocess.run(cmd, cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                       timeout=timeout)
    return p.returncode, p.stdout


def blocks(md):
    """(chapter, section title, info string, text) of each fenced block, in order: the
    chapter is the enclosing level-1 or level-2 heading, the section the nearest one."""
    out, chapter, section, lines, i = [], "", "", md.splitlines(), 0
    while i < len(lines):
        line = lines[i]
        if line.startswith("#") and not line.startswith("#!"):
            section = line.lstrip("#").strip()
            if not line.startswith("###"):
                chapter = section
        m = re.match(r"^```(\S*)\s*$", line)
        if m:
            j = i + 1
            while j < len(lines) and not lines[j].startswith("```"):
                j += 1
            out.append((chapter, section, m.group(1), "\n".join(lines[i + 1:j])))
            i = j
        i += 1
    return out


NUM = re.compile(r"(?<![\w.])-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?(?![\w.])")


def numbers_shown(text):
    """Numbers outside quoted strings, with the tolerance of their printed digits."""
    text = re.sub(r'"(?:[^"\\]|\\.)*"', '""', text)
    out = []
    for s in NUM.findall(text):
        mant, _, exp = s.lower().partition("e")
        d = len(mant.split(".")[1]) if "." in mant else 0
        out.append((s, float(s), 0.5 * 10.0 ** (int(exp or 0) - d) * (1 + 1e-9)))
    return out


def numbers_in(obj, acc):
    if isinstance(obj, bool) or obj is None:
        return acc
    if isinstance(obj, (int, float)):
        acc.append(float(obj))
    elif isinstance(obj, dict):
        for v in obj.values():
            numbers_in(v, acc)
    elif isinstance(obj, list):
        for v in obj:
            numbers_in(v, acc)
    return acc


def check_lines(expected, output, what):
    for line in expected.splitlines():
        if line.strip() and line.strip() != "..." and line.rstrip() not in output:
            fail(f"{what}: expected the line {line.strip()!r}; the output was:\n{output}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--source", required=True)
    ap.add_argument("--build", required=True)
    ap.add_argument("--cxx", required=True)
    ap.add_argument("--compiled", required=True)
    ap.add_argument("--compiled-io", default="")  # ase::io's compiled library (the JSON readers and writers)
    ap.add_argument("--include-dirs", default="")
    ap.add_argument("--defines", default="")  # comma-separated, e.g. ASE_USE_LAPACK=1
    ap.add_argument("--libs", default="")     # comma-separated libraries to link after the compiled library
    ap.add_argument("--python", default="")
    ap.add_argument("--work", default="")
    a = ap.parse_args()
    program = os.path.join(a.build, "examples", "cli", "ase")
    work = a.work or tempfile.mkdtemp(prefix="ase-newcomer-")
    os.makedirs(work, exist_ok=True)
    clone = os.path.join(work, "ase")
    shutil.rmtree(clone, ignore_errors=True)

    # 1. a fresh clone
    if run(["git", "-C", a.source, "rev-parse", "--is-inside-work-tree"], a.source)[0] == 0:
        rc, out = run(["git", "clone", "--quiet", "--no-hardlinks", a.source, clone], work)
        if rc:
            fail(f"git clone {a.source}: {out}")
            return 1
        print("fresh clone of " + run(["git", "-C", clone, "log", "-1", "--format=%h %s"], clone)[1].strip())
    else:
        print("not a git checkout: using the source tree as it is")
        shutil.copytree(a.source, clone, ignore=shutil.ignore_patterns("build", ".git"))
    for f in ["examples/data/free-flyer.op4", "examples/data/free-flyer.json", "examples/data/free-flyer-m06.json"]:
        if not os.path.isfile(os.path.join(clone, f)):
            fail(f"the fresh clone has no {f}")

    # 2. the set-up
    readme = open(os.path.join(clone, "README.md")).read()
    for c in ["cmake --workflow --preset demo", "cmake --workflow --preset test"]:
        if c not in readme:
            fail(f"README: the set-up command '{c}' is missing")
    presets = json.load(open(os.path.join(clone, "CMakePresets.json")))
    demo = [b for b in presets["buildPresets"] if b["name"] == "demo"]
    if not demo or "ase_cli" not in demo[0].get("targets", []):
        fail("CMakePresets.json: the demo build preset does not build ase_cli (the ase program)")
    dconf = [c for c in presets["configurePresets"] if c["name"] == "demo"]
    base = [c for c in presets["configurePresets"] if c["name"] == "base"]
    if not (dconf and base and base[0].get("binaryDir") == "${sourceDir}/build/${presetName}"):
        fail("CMakePresets.json: the demo preset no longer builds in build/demo")
    env = dict(os.environ)
    env.pop("ASE_SANITIZE", None)
    rc, out = run(["cmake", "--preset", "demo"], clone, env)
    if rc:
        fail("cmake --preset demo in the fresh clone failed:\n" + out)
    if not os.access(program, os.X_OK):
        fail(f"{program} is not built")
        return 1

    incs = []
    # the compiler's own directories (e.g. /usr/include) must not be given again
    for d in [os.path.join(clone, "include")] + [x for x in a.include_dirs.split(";")
                                                  if x and x.rstrip("/") not in ("/usr/include", "/usr/local/include")]:
        incs += ["-isystem" if d != os.path.join(clone, "include") else "-I", d]

    def compile_and_run(code, name):
        src = os.path.join(work, name + ".cpp")
        exe = os.path.join(work, name)
        open(src, "w").write(code + "\n")
        defs = ["-D" + d for d in a.defines.split(",") if d]
        libs = [x for x in a.libs.split(",") if x]
        rc, out = run([a.cxx, "-std=c++17", "-O1", "-DASE_COMPILED=1"] + defs + incs + [src] + ([a.compiled_io] if a.compiled_io else []) + [a.compiled] + libs +
                      ["-o", exe, "-pthread"], work)
        if rc:
            fail(f"{name}: does not compile:\n{out}")
            return None
        rc, out = run([exe], clone)
        if rc:
            fail(f"{name}: exit code {rc}:\n{out}")
        return out

    # 3. the first program
    docs = [("README.md", readme), ("docs/tutorial.md", open(os.path.join(clone, "docs", "tutorial.md")).read())]
    first = [t for _, s, info, t in blocks(readme) if info == "cpp" and s == "A first program" and "int main" in t]
    if not first:
        fail("README: no first program (a cpp block with int main under 'A first program')")
    else:
        out = compile_and_run(first[0], "first_program")
        if out is not None:
            tail = first[0][first[0].rfind("std::cout"):]
            shown = numbers_shown(tail[tail.find("//"):]) if "//" in tail else []
            printed = [float(x) for x in NUM.findall(out)]
            if not shown:
                fail("README, first program: no numbers in the comment after its output line")
            for s, v, tol in shown:
                if not any(abs(p - v) <= tol for p in printed):
                    fail(f"README, first program: the comment shows {s}; it printed: {out.strip()}")
            print("first program: " + out.strip())

    # 4. the commands, outputs and snippets of the README and the tutorial
    penv = dict(env)
    penv["PYTHONPATH"] = os.path.join(a.build, "python") + os.pathsep + penv.get("PYTHONPATH", "")
    n_run = 0
    for doc, md in docs:
        bl = blocks(md)
        last = {"output": None, "file": None, "section": None}
        for idx, (chapter, section, info, text) in enumerate(bl):
            if "optional" in chapter.lower() or section == "Set-up":
                continue
            nxt = bl[idx + 1][2:] if idx + 1 < len(bl) and bl[idx + 1][1] == section else None
            if info == "sh":
                cmds = text.replace("\\\n", " ").splitlines()
                outs = []
                for c in cmds:
                    c = c.split(" #")[0].strip()
                    if not c or c.startswith("cmake --workflow") or c.startswith("sudo "):
                        continue
                    if "pip install" in c:  # the module of BUILD/python stands for it (see above)
                        continue
                    argv = shlex.split(c)
                    if argv[0] == "build/demo/examples/cli/ase":
                        argv[0] = program
                    elif argv[0].startswith("build/"):
                        fail(f"{doc} ({section}): '{c}' uses a path a newcomer does not have")
                        continue
                    rc, out = run(argv, clone, env)
                    n_run += 1
                    if rc:
                        fail(f"{doc} ({section}): '{c}' exited with {rc}:\n{out}")
                    outs.append(out)
                    if "-o" in argv:
                        last["file"] = os.path.join(clone, argv[argv.index("-o") + 1])
                last.update(output="".join(outs), section=section)
                if nxt and nxt[0] == "text":
                    check_lines(nxt[1], last["output"], f"{doc} ({section})")
            elif info == "json" and last["file"] and last["section"] == section:
                if not os.path.isfile(last["file"]):
                    fail(f"{doc} ({section}): {last['file']} was not written")
                    continue
                values = numbers_in(json.load(open(last["file"])), [])
                for s, v, tol in numbers_shown(text):
                    if not any(abs(x - v) <= tol for x in values):
                        fail(f"{doc} ({section}): {s} is not in {os.path.basename(last['file'])} "
                             f"(to its printed digits)")
            elif info == "cpp" and "int main" in text and not (doc == "README.md" and section == "A first program"):
                out = compile_and_run(text, "snippet%d" % idx)
                n_run += 1
                if out is not None and nxt and nxt[0] == "text":
                    check_lines(nxt[1], out, f"{doc} ({section}), C++")
            elif info == "python":
                if not a.python:
                    print(f"{doc} ({section}): the Python module is not built: its snippet is skipped")
                    continue
                script = os.path.join(work, "snippet%d.py" % idx)
                open(script, "w").write(text.replace("pip install", "# pip install") + "\n")
                rc, out = run([a.python, script], clone, penv)
                n_run += 1
                if rc:
                    fail(f"{doc} ({section}), Python: exit code {rc}:\n{out}")
                elif nxt and nxt[0] == "text":
                    check_lines(nxt[1], out, f"{doc} ({section}), Python")
    print(f"{n_run} commands and snippets run in {clone}")
    if failures:
        print(f"{len(failures)} difference(s) between the docs and what the commands print")
        return 1
    if not a.work:
        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
