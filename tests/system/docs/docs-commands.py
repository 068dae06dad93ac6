#!/usr/bin/env python3
"""Runs the command blocks of gripd's Markdown documents, as written.

A command block is a fenced block whose info string is sh, bash or shell.
Each is run with bash -e (a failing command fails the block) and -o pipefail
in a scratch copy of a fresh clone after the main job (scripts/demo.sh):
the source tree's files are linked in, build/release is this build, build/venv
the venv of GRIPD_PYTHON, ../shared the shared data folder, and the programs
are on PATH as if installed. Blocks of one document run in order in the same
folder, so a block can use what an earlier one wrote.

A block that cannot run here (root, a CAN interface, systemd, minutes of
building) is marked on the line before its fence:
    <!-- docs-test: skip: the reason -->
and is listed with its reason. Any other block that fails fails the test.

Usage: docs-commands.py --source DIR --build DIR --venv DIR --shared DIR
                        [--timeout S] [--keep DIR] FILE.md...
--keep DIR: make the scratch copy in DIR (new) and leave it there, for a
test that checks what the commands wrote (one FILE.md then).
"""
import argparse
import contextlib
import os
import re
import subprocess
import sys
import tempfile
import time

FENCE = re.compile(r'^(\s*)(```+|~~~+)\s*([A-Za-z0-9_+-]*)')
SKIP = re.compile(r'<!--\s*docs-test:\s*skip:\s*(.*?)\s*-->')
SHELLS = {'sh', 'bash', 'shell'}


def blocks(path):
    """(line of the fence, info, text, skip reason or None) for each fenced block."""
    with open(path, encoding='utf-8') as f:
        lines = f.read().split('\n')
    out = []
    i = 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if not m:
            i += 1
            continue
        fence, info, start = m.group(2), m.group(3).lower(), i
        body = []
        i += 1
        while i < len(lines) and not lines[i].strip().startswith(fence[:3]):
            body.append(lines[i])
            i += 1
        prev = lines[start - 1] if start > 0 else ''
        skip = SKIP.search(prev)
        out.append((start + 1, info, '\n'.join(body) + '\n', skip.group(1) if skip else None))
        i += 1
    return out


def workspace(tmp, source, build, venv, shared):
    """A fresh clone after the main job, made of links: tmp/gripd and tmp/shared."""
    top = os.path.join(tmp, 'gripd')
    os.makedirs(os.path.join(top, 'build'))
    for name in os.listdir(source):
        if name in ('build', '.git'):
            continue
        os.symlink(os.path.join(source, name), os.path.join(top, name))
    os.symlink(build, os.path.join(top, 'build', 'release'))
    os.symlink(venv, os.path.join(top, 'build', 'venv'))
    if shared:
        os.symlink(shared, os.path.join(tmp, 'shared'))
    return top


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--source', required=True)
    ap.add_argument('--build', required=True)
    ap.add_argument('--venv', required=True)
    ap.add_argument('--shared', default='')
    ap.add_argument('--timeout', type=float, default=180)
    ap.add_argument('--keep', default='')
    ap.add_argument('files', nargs='+')
    a = ap.parse_args()
    source = os.path.abspath(a.source)
    build = os.path.abspath(a.build)
    # the programs as if installed (gripd in sbin, the others in bin)
    path = os.pathsep.join([os.path.join(build, 'src', 'daemon'), os.path.join(build, 'sim'),
                            os.path.join(build, 'src', 'tools'), os.environ.get('PATH', '')])
    env = dict(os.environ, PATH=path, LC_ALL='C.UTF-8')
    env.pop('JOURNAL_STREAM', None)
    ran = failed = skipped = 0
    for md in a.files:
        rel = os.path.relpath(os.path.abspath(md), source)
        if a.keep:
            os.makedirs(a.keep)
            holder = contextlib.nullcontext(os.path.abspath(a.keep))
        else:
            holder = tempfile.TemporaryDirectory(prefix='docs-commands.')
        with holder as tmp:
            top = workspace(tmp, source, build, os.path.abspath(a.venv), a.shared)
            for line, info, text, skip in blocks(md):
                if info not in SHELLS:
                    continue
                where = '%s:%d' % (rel, line)
                if skip is not None:
                    skipped += 1
                    print('docs-commands: %s: skipped: %s' % (where, skip))
                    continue
                ran += 1
                t0 = time.monotonic()
                try:
                    p = subprocess.run(['bash', '-e', '-o', 'pipefail', '-c', text], cwd=top, env=env,
                                       stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                       stderr=subprocess.STDOUT, timeout=a.timeout)
                    rc, out = p.returncode, p.stdout.decode('utf-8', 'replace')
                except subprocess.TimeoutExpired as e:
                    rc, out = 'timeout', (e.stdout or b'').decode('utf-8', 'replace')
                dt = time.monotonic() - t0
                if rc == 0:
                    print('docs-commands: %s: ok (%.1f s)' % (where, dt))
                else:
                    failed += 1
                    print('docs-commands: FAIL: %s: status %s after %.1f s:' % (where, rc, dt))
                    for l in text.rstrip('\n').split('\n'):
                        print('    $ ' + l)
                    tail = out.rstrip('\n').split('\n')[-15:]
                    for l in tail:
                        print('    > ' + l)
    print('docs-commands: %d blocks run, %d failed, %d skipped (marked)' % (ran, failed, skipped))
    if ran == 0:
        print('docs-commands: FAIL: no command block found')
        return 1
    if failed:
        print('docs-commands: FAILED')
        return 1
    print('docs-commands: PASS')
    return 0


if __name__ == '__main__':
    sys.exit(main())
