#!/usr/bin/env python3
"""Checks a README "How to ..." section by doing what it says.

In the section, a fenced block whose info string is `sh` is a step: the blocks run in order, as
one bash script (-e, -o pipefail), in a scratch copy of the project's tracked files. A block
whose info string carries `file=<path>` (```cpp file=modules/x/X.cpp) shows code that must be
in the project as written: its text must appear verbatim in that file.

  --binaries <build>   the scratch copy's build/bin is <build>/bin (nothing to compile), and
                       OMNINDT_ROMFS points the image at the scratch copy's ROMFS
  --fresh-build        the steps build the scratch copy themselves (modules, topics)

Exit status 0 when every step succeeded and every shown file matches; the failing step's
output otherwise. The scratch copy is removed unless --keep.
"""
import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile

FENCE = re.compile(r"^```(.*)$")


def section_blocks(readme_text, title):
    """The fenced blocks of the `## <title>` section: [(info string, text)]."""
    lines = readme_text.splitlines()
    start = next((i for i, l in enumerate(lines) if l.strip() == "## " + title), None)
    if start is None:
        raise SystemExit(f"check_howto: README has no section '## {title}'")
    blocks, info, body, inside = [], "", [], False
    for line in lines[start + 1:]:
        if not inside and line.startswith("## "):
            break
        m = FENCE.match(line.strip()) if line.strip().startswith("```") else None
        if m and not inside:
            inside, info, body = True, m.group(1).strip(), []
        elif m and inside:
            inside = False
            blocks.append((info, "\n".join(body) + "\n"))
        elif inside:
            body.append(line)
    if inside:
        raise SystemExit(f"check_howto: an unclosed code block in '## {title}'")
    return blocks


def dedent_block(text):
    """README blocks inside list items are indented: compare them without that indent."""
    lines = [l for l in text.splitlines()]
    indents = [len(l) - len(l.lstrip()) for l in lines if l.strip()]
    cut = min(indents) if indents else 0
    return "\n".join(l[cut:] for l in lines).strip("\n")


def tracked_files(root):
    try:
        # Tracked and new (not ignored) files: the tree as the developer has it, without builds.
        out = subprocess.run(["git", "-C", root, "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
                             check=True, capture_output=True).stdout
        return [p for p in out.decode().split("\0") if p]
    except (OSError, subprocess.CalledProcessError):
        skip = {"build", ".git"}
        files = []
        for dirpath, dirnames, filenames in os.walk(root):
            dirnames[:] = [d for d in dirnames if d not in skip and not d.startswith("build")]
            files += [os.path.relpath(os.path.join(dirpath, f), root) for f in filenames]
        return files


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("section", help="the section title after '## ', e.g. 'How to add an airframe'")
    ap.add_argument("--root", default=os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
    mode = ap.add_mutually_exclusive_group(required=True)
    mode.add_argument("--binaries", metavar="BUILD_DIR")
    mode.add_argument("--fresh-build", action="store_true")
    ap.add_argument("--keep", action="store_true", help="keep the scratch copy")
    args = ap.parse_args()

    root = os.path.abspath(args.root)
    with open(os.path.join(root, "README.md"), encoding="utf-8") as f:
        blocks = section_blocks(f.read(), args.section)
    steps = [text for info, text in blocks if info.split()[:1] == ["sh"] and "file=" not in info]
    shown = [(re.search(r"file=(\S+)", info).group(1), text) for info, text in blocks if "file=" in info]
    if not steps and not shown:
        raise SystemExit(f"check_howto: '## {args.section}' has no sh steps and no file= blocks")

    failures = 0
    for path, text in shown:
        full = os.path.join(root, path)
        if not os.path.isfile(full):
            print(f"check_howto: the README shows {path}, which does not exist")
            failures += 1
            continue
        with open(full, encoding="utf-8") as f:
            content = f.read()
        if dedent_block(text) not in content:
            print(f"check_howto: the README's {path} is not what the file holds:\n{dedent_block(text)}")
            failures += 1
        else:
            print(f"check_howto: {path} is as the README shows it")

    scratch = tempfile.mkdtemp(prefix="omnindt-howto-")
    try:
        for rel in tracked_files(root):
            src = os.path.join(root, rel)
            if not os.path.isfile(src):
                continue  # deleted in the working tree
            dst = os.path.join(scratch, rel)
            os.makedirs(os.path.dirname(dst), exist_ok=True)
            shutil.copy2(src, dst)
        env = dict(os.environ)
        if args.binaries:
            build = os.path.abspath(args.binaries)
            os.makedirs(os.path.join(scratch, "build"), exist_ok=True)
            os.symlink(os.path.join(build, "bin"), os.path.join(scratch, "build", "bin"))
            env["OMNINDT_ROMFS"] = os.path.join(scratch, "ROMFS")
        script = "set -euo pipefail\n" + "".join(f"# --- step {i + 1}\n{s}" for i, s in enumerate(steps))
        print(f"check_howto: running the {len(steps)} steps of '## {args.section}' in {scratch}", flush=True)
        result = subprocess.run(["bash", "-c", script], cwd=scratch, env=env)
        if result.returncode != 0:
            print(f"check_howto: a step of '## {args.section}' failed (exit {result.returncode})")
            failures += 1
    finally:
        if args.keep:
            print(f"check_howto: kept {scratch}")
        else:
            shutil.rmtree(scratch, ignore_errors=True)
    if failures == 0:
        print(f"check_howto: '## {args.section}' does what it says")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
