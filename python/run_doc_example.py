#!/usr/bin/python3
"""Runs the Python block of a document's "## Worked example" section as written, in a temporary
folder that links the source tree's studies/ (the example reads studies/ and writes runs/), and
checks that the files it saves with savefig exist and are not empty.
Usage: run_doc_example.py DOC.md SOURCE_DIR   (PYTHONPATH must reach the built module)"""
import os
import re
import subprocess
import sys
import tempfile


def main():
    doc, src = sys.argv[1], sys.argv[2]
    text = open(doc, encoding="utf-8").read()
    section = text.split("## Worked example", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```python\n(.*?)```", section, flags=re.S)
    if len(blocks) != 1:
        sys.exit(f"FAIL: {doc}: one python block expected in the worked example, found {len(blocks)}")
    code = blocks[0]
    with tempfile.TemporaryDirectory(prefix="fluidize_doc_") as tmp:
        os.symlink(os.path.join(src, "studies"), os.path.join(tmp, "studies"))
        os.makedirs(os.path.join(tmp, "runs", "py"))
        r = subprocess.run([sys.executable, "-c", code], cwd=tmp)
        if r.returncode != 0:
            sys.exit(f"FAIL: the worked example of {doc} exited {r.returncode}")
        for name in re.findall(r'savefig\("([^"]+)"', code):
            path = os.path.join(tmp, name)
            if not os.path.isfile(path) or os.path.getsize(path) == 0:
                sys.exit(f"FAIL: the example did not write {name}")
            print(f"ok: {name} ({os.path.getsize(path)} bytes)")
    print("ok: worked example of", doc)


if __name__ == "__main__":
    main()
