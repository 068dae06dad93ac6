#!/usr/bin/env python3
"""The bench's judge must fail a bad bench: takes the console of a real
hil_bench run, damages one run's recorded log in one way at a time (the dump
re-encoded with its new SHA-256), and checks that hil_check.py then fails
with the expected reason.

Usage: hil_mutate.py --console FILE --work DIR -- HIL_CHECK_ARGS...
(HIL_CHECK_ARGS: hil_check.py's --dbc --gripsim --gripd --conf.)
"""
import base64
import gzip
import hashlib
import os
import re
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', 'pylib'))
import hil_check as hc  # noqa: E402
from gripd_testlib import e2e_crc  # noqa: E402


def lines_of(run):
    return run['dumps']['rec.log'].decode().splitlines(True)


def frame(line):
    m = hc.LINE.match(line)
    return (int(m.group(4), 16), bytearray.fromhex(m.group(5))) if m else (None, None)


def with_frame(line, data):
    head = line[:line.index('#') + 1]
    return head + data.hex().upper() + '\n'


def protect(ident, data):
    data[0] = e2e_crc(data, ident)
    return data


def drop_estimate(lines):
    """one GRIPD_FORCES frame gone in the middle of the run"""
    idx = [k for k, l in enumerate(lines) if frame(l)[0] == 0x301]
    del lines[idx[len(idx) // 2]]
    return lines


def bad_crc(lines):
    """one estimate frame with its CRC byte flipped"""
    k = [k for k, l in enumerate(lines) if frame(l)[0] == 0x300][600]
    ident, data = frame(lines[k])
    data[0] ^= 0x5A
    lines[k] = with_frame(lines[k], data)
    return lines


def beta_off(lines):
    """every beta 0.5 deg off (500 raw steps), the CRC made good again"""
    out = []
    for l in lines:
        ident, data = frame(l)
        if ident == 0x300:
            raw = int.from_bytes(data[2:4], 'little', signed=True) + 500
            data[2:4] = max(-32767, min(32767, raw)).to_bytes(2, 'little', signed=True)
            l = with_frame(l, protect(ident, data))
        out.append(l)
    return out


def stale_valid(lines):
    """VALID set on every estimate frame that had it clear after 6 s of the run"""
    t0 = hc.parse_log_lines(lines)[0][0]
    out = []
    for l in lines:
        ident, data = frame(l)
        m = hc.LINE.match(l)
        if ident in hc.EST_IDS and int(m.group(1)) * 1000000 + int(m.group(2)) - t0 > 6000000 and not data[1] & 0x10:
            data[1] |= 0x10
            l = with_frame(l, protect(ident, data))
        out.append(l)
    return out


def foreign_frame(lines):
    """one ESP_STEERING frame that gripsim did not send"""
    k = [k for k, l in enumerate(lines) if frame(l)[0] == 0x0B2][300]
    ident, data = frame(lines[k])
    data[4] ^= 0x01
    lines[k] = with_frame(lines[k], protect(ident, data))
    return lines


# mutation, run it damages, what hil_check must say
CASES = [
    (drop_estimate, 'nominal', r'incomplete|without an estimate set'),
    (bad_crc, 'nominal', r'bad CRC or counter'),
    (beta_off, 'nominal', r'beta_deg RMSE [0-9.]+ over the bench limit'),
    (stale_valid, 'stop', r'VALID on stale inputs'),
    (stale_valid, 'busoff', r'heartbeat carries VALID'),
    (foreign_frame, 'badcrc', r"is not gripsim's"),
]


def console_with(text, run_name, new_log):
    """The console's lines of one run only, its rec.log dump replaced."""
    out, keep, skip = [], False, False
    for line in text.splitlines(True):
        m = re.search(r'HIL-RUN (\S+) ', line)
        if m:
            keep = m.group(1) == run_name
        if not keep:
            continue
        if line.startswith('HIL-DUMP-BEGIN %s rec.log ' % run_name):
            raw = gzip.compress(new_log.encode())
            out.append('HIL-DUMP-BEGIN %s rec.log %s\n' % (run_name, hashlib.sha256(raw).hexdigest()))
            out.append(base64.encodebytes(raw).decode())
            skip = True
            continue
        if skip:
            if line.startswith('HIL-DUMP-END'):
                skip = False
                out.append(line)
            continue
        out.append(line)
    return ''.join(out)


def main():
    argv = sys.argv[1:]
    sep = argv.index('--')
    opts, check_args = argv[:sep], argv[sep + 1:]
    console = opts[opts.index('--console') + 1]
    work = opts[opts.index('--work') + 1]
    os.makedirs(work, exist_ok=True)
    text = open(console, errors='replace').read()
    runs = {r['name']: r for r in hc.parse_console(console)}
    failures = 0
    for fn, run_name, expect in CASES:
        if run_name not in runs:
            print('hil_mutate: FAIL: the console has no run %s' % run_name)
            failures += 1
            continue
        name = '%s-%s' % (fn.__name__, run_name)
        log = ''.join(fn(lines_of(runs[run_name])))
        path = os.path.join(work, name + '.console')
        with open(path, 'w') as f:
            f.write(console_with(text, run_name, log))
        p = subprocess.run([sys.executable, os.path.join(os.path.dirname(os.path.abspath(__file__)), 'hil_check.py'),
                            '--console', path, '--work', os.path.join(work, name), '--partial'] + check_args,
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, universal_newlines=True)
        ok = p.returncode == 1 and re.search(expect, p.stdout)
        print('hil_mutate: %s: %s (%s): hil_check status %d, %s' % (
            'PASS' if ok else 'FAIL', name, fn.__doc__, p.returncode,
            'said /%s/' % expect if ok else 'did not say /%s/' % expect))
        if not ok:
            failures += 1
            sys.stdout.write(p.stdout[-3000:])
    print('hil_mutate: %d of %d damaged benches failed as they must' % (len(CASES) - failures, len(CASES)))
    return 1 if failures else 0


if __name__ == '__main__':
    sys.exit(main())
