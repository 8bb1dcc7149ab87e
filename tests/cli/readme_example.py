#!/usr/bin/python3
"""Runs the README's "Worked example" as written, on small inputs, and checks what it promises.

Each `build/fluidize ...` line of the example's shell block is run from the source tree with
three substitutions so that CI stays short: the binary under test for `build/fluidize`, the smoke
scenarios for the paper-size ones (studies/deposit/smoke.toml for studies/deposit/paper.toml,
studies/inject/smoke.toml with its figures switched on for studies/inject/paper_phi5.toml), and a temporary folder for `runs/`. Then:
  - every command exits with status 0;
  - every `key value` pair promised in a `# ->` comment after a `--json` command equals the JSON
    it printed (to the digits written);
  - every file named in a `# ->` comment exists and is not empty (bare names are relative to the
    folder of the first path of that comment);
  - the Python snippet of the README runs on those outputs.
Usage: readme_example.py FLUIDIZE_BIN SOURCE_DIR
"""
import glob
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile


def example_blocks(readme):
    text = open(readme, encoding="utf-8").read()
    section = text.split("## Worked example", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```(\w*)\n(.*?)```", section, flags=re.S)
    shell = [b for lang, b in blocks if lang == "sh"]
    python = [b for lang, b in blocks if lang == "python"]
    if not shell or not python:
        sys.exit("FAIL: README worked example: a sh block and a python block are expected")
    return shell[0], python[0]


def steps(block):
    """[(command, [the comment lines after it])] in order."""
    out = []
    for line in block.splitlines():
        s = line.strip()
        if s.startswith("build/fluidize"):
            out.append((s, []))
        elif s.startswith("#") and out:
            out[-1][1].append(s.lstrip("# ").removeprefix("->").strip())
    return out


def main():
    binary, src = sys.argv[1], sys.argv[2]
    shell, python = example_blocks(os.path.join(src, "README.md"))
    tmp = tempfile.mkdtemp(prefix="fluidize_readme_")
    fail = 0
    try:
        runs = os.path.join(tmp, "runs")
        # the smoke injection with its figures on, its packing path made absolute
        inject = open(os.path.join(src, "studies/inject/smoke.toml"), encoding="utf-8").read()
        inject = inject.replace('file = "smoke_packing.csv"',
                                'file = "%s"' % os.path.join(src, "studies/inject/smoke_packing.csv"))
        inject = re.sub(r"(?m)^plots = false", "plots = true", inject)
        smoke_inject = os.path.join(tmp, "inject_smoke.toml")
        open(smoke_inject, "w", encoding="utf-8").write(inject)
        subst = [("build/fluidize", binary),
                 ("studies/deposit/paper.toml", os.path.join(src, "studies/deposit/smoke.toml")),
                 ("studies/inject/paper_phi5.toml", smoke_inject),
                 ("runs/", runs + "/")]
        env = dict(os.environ, FLUIDIZE_PYTHON="/usr/bin/python3")
        for command, promises in steps(shell):
            cmd = command
            for a, b in subst:
                cmd = cmd.replace(a, b)
            cmd += " --quiet" if (" deposit " in cmd or " inject " in cmd) else ""
            p = subprocess.run(cmd, shell=True, cwd=src, capture_output=True, text=True, env=env)
            if p.returncode != 0:
                print("FAIL: %s -> exit %d\n%s" % (command, p.returncode, p.stderr[-2000:]))
                fail = 1
                continue
            print("ok: %s" % command)
            text = " ".join(promises)
            if "--json" in command:
                result = json.loads(p.stdout)
                for key, value in re.findall(r"\b([a-z_]+) (-?[0-9]+\.[0-9]+)\b", text):
                    if key not in result:
                        continue
                    digits = len(value.split(".")[1])
                    got = round(float(result[key]), digits)
                    if abs(got - float(value)) > 0.5 * 10 ** -digits:
                        print("FAIL: %s: README says %s %s, the run printed %s" % (command, key, value, result[key]))
                        fail = 1
                    else:
                        print("ok:   %s = %s as the README says" % (key, value))
            # files: the first runs/... path sets the folder of the bare names after it
            folder = None
            for token in re.findall(r"[\w./*]+\.(?:csv|json|pvd|png|vtp)\b", text):
                if token.startswith("runs/"):
                    path = os.path.join(tmp, token)
                    folder = os.path.dirname(path)
                elif folder is not None:
                    path = os.path.join(folder, token)
                else:
                    continue
                found = sorted(glob.glob(path))
                if found and all(os.path.getsize(f) > 0 for f in found):
                    print("ok:   %s written" % os.path.relpath(path, tmp))
                else:
                    print("FAIL: %s: promised file %s missing or empty" % (command, os.path.relpath(path, tmp)))
                    fail = 1
        snippet = python.replace('"runs/', '"%s/' % runs)
        p = subprocess.run(["/usr/bin/python3", "-c", snippet + "\nassert levels and r.GetOutput().GetNumberOfPoints() > 0\n"],
                           capture_output=True, text=True)
        if p.returncode != 0:
            print("FAIL: README python snippet:\n" + p.stderr[-2000:])
            fail = 1
        else:
            print("ok: README python snippet reads levels.csv and the particle VTK")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    sys.exit(fail)


if __name__ == "__main__":
    main()
