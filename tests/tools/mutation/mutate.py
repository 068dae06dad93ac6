#!/usr/bin/env python3
"""The mutation campaign: real candump logs, mutated, through gripd's offline mode.

Each mutated log is made from one of the base logs (a window of it, for the
long ones) with one to four mutations, chosen by a seeded generator: bit
flips, a truncation, random and binary lines, deleted blocks, duplicated
blocks, swapped lines, time jumps forward and back (from 50 ms to 30 days),
over-long lines, CRLF line ends and NUL bytes, and frames whose data is
longer or shorter than it should be. Every one must replay to its end:

  - exit status 0, no sanitizer report, the summary line written and every
    line of the log read (the counters' lines= is the log's line count);
  - output bounded by input: lines out <= K x lines in + C. A line costs at
    most one estimate set and the heartbeat sets of one trigger timeout
    (TimeoutCycles + 1 of them; a longer gap gets one), each of N frames: with
    the five outputs and four timeout cycles of every configuration used
    here, K = 5 x (4 + 2) = 30. C covers the start-up's message timeouts;
  - time bounded: each run under --timeout seconds;
  - every estimate finite (--dump-estimates: no nan or inf in any field).

Log i is made from the generator seeded with "SEED:i" alone, so a failure is
reproduced with --only i (and --keep DIR keeps the log and gripd's output).
Usage:
  mutate.py --gripd GRIPD --dbc-out DBC --base NAME=CONF,DBC,LOG [--base ...]
            [--count 300] [--seed 12] [--window 4000] [--only I] [--keep DIR]
A longer campaign is the same with a larger --count (and another --seed).
"""
import argparse
import math
import os
import random
import re
import shutil
import subprocess
import sys
import tempfile
import time

TS = re.compile(rb'^\((\d+)\.(\d+)\)')
FRAME = re.compile(rb'^(\(\d+\.\d+\) \S+ [0-9A-Fa-f]+#)([0-9A-Fa-f]*)(.*)$')
K_DEFAULT, C_DEFAULT = 30, 100


def bitflip(rng, lines):
    for _ in range(rng.randint(1, 8)):
        if not lines:
            return
        i = rng.randrange(len(lines))
        if lines[i]:
            b = bytearray(lines[i])
            j = rng.randrange(len(b))
            b[j] ^= 1 << rng.randrange(8)
            lines[i] = bytes(b).replace(b'\n', b'\x0b')


def random_lines(rng, lines):
    alphabet = b'()#.0123456789ABCDEFabcdef vcan0RTRxyz-_:'
    for _ in range(rng.randint(1, 5)):
        n = rng.randint(0, 100)
        text = bytes(rng.choice(alphabet) for _ in range(n))
        if rng.random() < 0.5:
            text = b'(' + text
        lines.insert(rng.randint(0, len(lines)), text)


def binary_lines(rng, lines):
    for _ in range(rng.randint(1, 3)):
        n = rng.randint(1, 200)
        text = bytes(rng.choice([c for c in range(256) if c != 10]) for _ in range(n))
        lines.insert(rng.randint(0, len(lines)), text)


def delete_block(rng, lines):
    if len(lines) < 2:
        return
    i = rng.randrange(len(lines))
    del lines[i:i + rng.randint(1, 200)]


def duplicate_block(rng, lines):
    if not lines:
        return
    i = rng.randrange(len(lines))
    block = lines[i:i + rng.randint(1, 200)]
    j = rng.randint(0, len(lines))
    lines[j:j] = block


def swap_lines(rng, lines):
    if len(lines) < 2:
        return
    for _ in range(rng.randint(1, 20)):
        i = rng.randrange(len(lines))
        j = min(len(lines) - 1, i + 1) if rng.random() < 0.7 else rng.randrange(len(lines))
        lines[i], lines[j] = lines[j], lines[i]


def time_jump(rng, lines):
    """From a random line on, every time moves by the same amount."""
    if not lines:
        return
    span = rng.choice([0.05, 1, 60, 3600, 86400, 30 * 86400])
    shift_us = int(span * 1e6) * (1 if rng.random() < 0.6 else -1)
    for i in range(rng.randrange(len(lines)), len(lines)):
        m = TS.match(lines[i])
        if not m:
            continue
        frac = m.group(2)
        t = int(m.group(1)) * 10 ** len(frac) + int(frac)
        t = max(0, t + shift_us * 10 ** len(frac) // 10 ** 6)
        sec, rest = divmod(t, 10 ** len(frac))
        lines[i] = b'(%d.%0*d)' % (sec, len(frac), rest) + lines[i][m.end():]


def overlong(rng, lines):
    n = rng.randint(513, 5000)
    if lines and rng.random() < 0.5:
        i = rng.randrange(len(lines))
        lines[i] = lines[i] + b'0' * n
    else:
        lines.insert(rng.randint(0, len(lines)), b'(1.000000) can0 123#' + b'A' * n)


def crlf_nul(rng, lines):
    if not lines:
        return
    if rng.random() < 0.5:
        every = rng.random() < 0.5
        for i in range(len(lines)):
            if every or rng.random() < 0.1:
                lines[i] += b'\r'
    else:
        for _ in range(rng.randint(1, 10)):
            i = rng.randrange(len(lines))
            j = rng.randint(0, len(lines[i]))
            lines[i] = lines[i][:j] + b'\x00' + lines[i][j:]


def length_change(rng, lines):
    for _ in range(rng.randint(1, 10)):
        if not lines:
            return
        i = rng.randrange(len(lines))
        m = FRAME.match(lines[i])
        if not m:
            continue
        data = m.group(2)
        if rng.random() < 0.5 and data:
            data = data[:rng.randrange(len(data))]
        else:
            data = data + b''.join(rng.choice([b'0', b'F', b'7', b'A']) for _ in range(rng.randint(1, 40)))
        lines[i] = m.group(1) + data + m.group(3)


MUTATIONS = [bitflip, random_lines, binary_lines, delete_block, duplicate_block, swap_lines,
             time_jump, overlong, crlf_nul, length_change, 'truncate']


def make_log(rng, base_lines, window):
    if len(base_lines) > window:
        i = rng.randrange(len(base_lines) - window)
        lines = base_lines[i:i + window]
    else:
        lines = list(base_lines)
    names = []
    truncate = False
    for _ in range(rng.randint(1, 4)):
        mut = rng.choice(MUTATIONS)
        if mut == 'truncate':
            truncate = True
            names.append('truncate')
        else:
            mut(rng, lines)
            names.append(mut.__name__)
    data = b'\n'.join(lines) + (b'\n' if lines else b'')
    if truncate and data:
        data = data[:rng.randrange(len(data))]
    return data, names


def line_count(data):
    return data.count(b'\n') + (1 if data and not data.endswith(b'\n') else 0)


def all_finite(csv_path):
    with open(csv_path, 'rb') as f:
        f.readline()
        for row in f:
            for field in row.rstrip(b'\n').split(b',')[2:]:
                if not math.isfinite(float(field)):
                    return False
    return True


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--gripd', required=True)
    ap.add_argument('--dbc-out', required=True)
    ap.add_argument('--base', action='append', required=True, help='NAME=CONF,DBC,LOG')
    ap.add_argument('--count', type=int, default=300)
    ap.add_argument('--seed', type=int, default=12)
    ap.add_argument('--window', type=int, default=4000, help='lines of a long base log per mutant')
    ap.add_argument('--timeout', type=float, default=20.0, help='seconds one replay may take')
    ap.add_argument('--k', type=float, default=K_DEFAULT)
    ap.add_argument('--c', type=int, default=C_DEFAULT)
    ap.add_argument('--only', type=int, default=None)
    ap.add_argument('--keep', default=None, help='keep every mutant and its output here')
    a = ap.parse_args()

    bases = []
    for spec in a.base:
        name, rest = spec.split('=', 1)
        conf, dbc, log = rest.split(',')
        if not os.path.exists(log) or not os.path.exists(dbc):
            print('mutate: base %s skipped (no %s)' % (name, log if not os.path.exists(log) else dbc))
            continue
        with open(log, 'rb') as f:
            bases.append((name, conf, dbc, f.read().split(b'\n')))
    if not bases:
        print('mutate: FAIL: no base log')
        return 1

    work = a.keep or tempfile.mkdtemp(prefix='gripd-mutate.')
    os.makedirs(work, exist_ok=True)
    failures = []
    worst_ratio, worst_time, total_in, total_out = 0.0, 0.0, 0, 0
    per_mut = {}
    started = time.monotonic()
    which = [a.only] if a.only is not None else range(a.count)
    for i in which:
        rng = random.Random('%d:%d' % (a.seed, i))
        name, conf, dbc, base_lines = bases[rng.randrange(len(bases))]
        data, muts = make_log(rng, base_lines, a.window)
        tag = 'm%04d-%s' % (i, name)
        log = os.path.join(work, tag + '.log')
        out = os.path.join(work, tag + '.out')
        csv = os.path.join(work, tag + '.csv')
        with open(log, 'wb') as f:
            f.write(data)
        t0 = time.monotonic()
        try:
            p = subprocess.run([a.gripd, '--config', conf, '--dbc-input', dbc, '--dbc-output', a.dbc_out,
                                '--input', log, '--output', out, '--dump-estimates', csv],
                               stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                               timeout=a.timeout)
            rc, err = p.returncode, p.stderr.decode('utf-8', 'replace')
        except subprocess.TimeoutExpired:
            rc, err = 'timeout', ''
        took = time.monotonic() - t0
        n_in = line_count(data)
        n_out = line_count(open(out, 'rb').read()) if os.path.exists(out) else 0
        why = []
        if rc != 0:
            why.append('exit status %s' % rc)
        if re.search(r'AddressSanitizer|LeakSanitizer|runtime error:', err):
            why.append('sanitizer report')
        if rc == 0 and not re.search(r': \d+ frames in, \d+ estimate sets out ', err):
            why.append('no summary line')
        m = re.search(r'counters: lines=(\d+) ', err)
        if rc == 0 and (not m or int(m.group(1)) != n_in):
            why.append('read %s of %d lines' % (m.group(1) if m else '?', n_in))
        if n_out > a.k * n_in + a.c:
            why.append('%d lines out for %d in' % (n_out, n_in))
        if os.path.exists(csv) and not all_finite(csv):
            why.append('an estimate not finite')
        for mu in muts:
            per_mut[mu] = per_mut.get(mu, 0) + 1
        if why:
            failures.append('%s (%s): %s' % (tag, '+'.join(muts), '; '.join(why)))
            print('mutate: FAIL: %s (%s): %s' % (tag, '+'.join(muts), '; '.join(why)))
            sys.stdout.write(''.join('  ' + ln + '\n' for ln in err.splitlines()
                                     if 'counters' not in ln)[-2000:])
        if n_in > 0:
            worst_ratio = max(worst_ratio, n_out / n_in)
        worst_time = max(worst_time, took)
        total_in += n_in
        total_out += n_out
        if not a.keep:
            for p_ in (log, out, csv):
                if os.path.exists(p_):
                    os.remove(p_)
    if not a.keep:
        shutil.rmtree(work, ignore_errors=True)
    n = len(which)
    print('mutate: %d logs from %s, seed %d: %d lines in, %d out; worst lines out / in %.2f '
          '(bound %g x in + %d); slowest replay %.2f s; %.1f s in all' %
          (n, ','.join(b[0] for b in bases), a.seed, total_in, total_out, worst_ratio, a.k, a.c,
           worst_time, time.monotonic() - started))
    print('mutate: mutations used: ' + ' '.join('%s=%d' % kv for kv in sorted(per_mut.items())))
    if failures:
        print('mutate: FAIL: %d of %d logs' % (len(failures), n))
        return 1
    print('mutate: PASS: %d of %d logs replayed to their end' % (n, n))
    return 0


if __name__ == '__main__':
    sys.exit(main())
