#!/usr/bin/env python3
"""Runs docs/fleet.md's commands as written (docs-commands.py) and checks
what they wrote: every drive's estimates as CSV with the documented columns
(read with the csv module, and with pandas when the interpreter has it),
the same estimates for a car's first drive with and without --state, the
learning carried into the later drives, the fleet's summary table. The
pandas snippet of the page runs too when pandas is there.

Usage: fleet-check.py --docs-commands PATH --source DIR --build DIR --venv DIR
                      [--shared DIR] [--expect-columns COLS] FLEET_MD
"""
import argparse
import csv
import glob
import os
import re
import subprocess
import sys
import tempfile

COLUMNS = ('t_us,status,vg_mps,yaw_rate_rps,beta_rad,beta_sd_rad,mu,mu_sd,'
           'fy11_n,fy12_n,fy21_n,fy22_n,fy_sd11_n,fy_sd12_n,fy_sd21_n,fy_sd22_n,nis,mu_used,'
           'c_front,c_front_sd,c_rear,c_rear_sd,yaw_zero_rps,steer_zero_rad,ay_zero_mps2,ay_gain')

fails = 0


def bad(msg):
    global fails
    fails += 1
    print('fleet-check: FAIL: ' + msg)


def read(path):
    with open(path, newline='') as f:
        r = csv.reader(f)
        return next(r), [row for row in r]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--docs-commands', required=True)
    ap.add_argument('--source', required=True)
    ap.add_argument('--build', required=True)
    ap.add_argument('--venv', required=True)
    ap.add_argument('--shared', default='')
    ap.add_argument('--expect-columns', default=COLUMNS)
    ap.add_argument('md')
    a = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix='fleet-check.') as tmp:
        ws = os.path.join(tmp, 'ws')
        p = subprocess.run([sys.executable, a.docs_commands, '--source', a.source, '--build', a.build,
                            '--venv', a.venv, '--shared', a.shared, '--keep', ws, a.md])
        if p.returncode != 0:
            bad('the page\'s commands failed (above)')
            return 1
        top = os.path.join(ws, 'gripd')
        fleet = os.path.join(top, 'fleet')
        logs = sorted(glob.glob(os.path.join(fleet, 'car*', 'drive*.log')))
        print('fleet-check: %d logs in %d cars' % (len(logs), len(glob.glob(os.path.join(fleet, 'car*')))))
        if len(logs) < 4:
            bad('fewer than 4 logs: the example no longer makes a fleet')
        cols = a.expect_columns.split(',')
        for log in logs:
            name = os.path.relpath(log, top)
            for kind in ('.csv', '.warm.csv'):
                path = log[:-4] + kind
                if not os.path.exists(path):
                    bad('%s: no %s' % (name, kind))
                    continue
                header, rows = read(path)
                if header != cols:
                    bad('%s%s: columns %s, the page documents %s' % (name, kind, header, cols))
                if len(rows) < 1000 or any(len(r) != len(header) for r in rows):
                    bad('%s%s: %d rows, or rows of another width' % (name, kind, len(rows)))
                try:
                    [float(x) for r in rows for x in r]
                    [int(r[1]) for r in rows]
                except ValueError as e:
                    bad('%s%s: not all numbers: %s' % (name, kind, e))
        # the carry-over: a car's first drive as without --state, the later ones not
        for car in sorted(glob.glob(os.path.join(fleet, 'car*'))):
            drives = sorted(glob.glob(os.path.join(car, 'drive*.log')))
            if not os.path.exists(os.path.join(car, 'learned.state')):
                bad('%s: no learned.state' % os.path.relpath(car, top))
            if len(drives) < 2:
                continue
            first = [read(drives[0][:-4] + k)[1] for k in ('.csv', '.warm.csv')]
            if first[0] != first[1]:
                bad('%s: the first drive differs with --state (nothing to read yet)' % os.path.relpath(drives[0], top))
            learned = ('c_front', 'c_front_sd', 'c_rear', 'c_rear_sd', 'yaw_zero_rps', 'steer_zero_rad',
                       'ay_zero_mps2')
            for d in drives[1:]:
                h, cold = read(d[:-4] + '.csv')
                _, warm = read(d[:-4] + '.warm.csv')
                moved = [c for c in learned if warm[0][h.index(c)] != cold[0][h.index(c)]]
                if not moved:
                    bad('%s: starts as without the state file: nothing carried over' % os.path.relpath(d, top))
                else:
                    print('fleet-check: ok %s: starts from what was learned (%s differ from a cold start)'
                          % (os.path.relpath(d, top), ' '.join(moved)))
            # by the last drive the stiffness itself is known better than configured
            h, cold = read(drives[-1][:-4] + '.csv')
            _, warm = read(drives[-1][:-4] + '.warm.csv')
            i = h.index('c_front_sd')
            if not float(warm[0][i]) < 0.9 * float(cold[0][i]):
                bad('%s: starts with c_front_sd %s, cold %s: the stiffness was not carried over'
                    % (os.path.relpath(drives[-1], top), warm[0][i], cold[0][i]))
            else:
                print('fleet-check: ok %s: c_front_sd %.4f at the start (cold %.4f)'
                      % (os.path.relpath(drives[-1], top), float(warm[0][i]), float(cold[0][i])))
        summary = os.path.join(fleet, 'summary.csv')
        if os.path.exists(summary):
            h, rows = read(summary)
            if len(rows) != len(logs):
                bad('summary.csv: %d rows for %d drives' % (len(rows), len(logs)))
            else:
                print('fleet-check: ok summary.csv: %d drives' % len(rows))
        else:
            bad('no fleet/summary.csv')
        # pandas, when this interpreter or the venv's has it
        py = None
        for cand in (os.path.join(a.venv, 'bin', 'python'), sys.executable):
            if subprocess.run([cand, '-c', 'import pandas'], stderr=subprocess.DEVNULL).returncode == 0:
                py = cand
                break
        if py is None:
            print('fleet-check: pandas is not installed: the CSV files were read with the csv module only')
        else:
            text = open(a.md, encoding='utf-8').read()
            for block in re.findall(r'^```python\n(.*?)^```', text, flags=re.S | re.M):
                p = subprocess.run([py, '-'], input=block.encode(), cwd=top, stdout=subprocess.PIPE,
                                   stderr=subprocess.STDOUT)
                print(p.stdout.decode(errors='replace'), end='')
                if p.returncode != 0:
                    bad('the page\'s pandas snippet failed')
            chk = ('import pandas as pd, sys\n'
                   'for p in sys.argv[1:]:\n'
                   '    df = pd.read_csv(p)\n'
                   '    assert list(df.columns) == %r, p\n'
                   '    assert all(str(t) in ("int64", "float64") for t in df.dtypes), (p, df.dtypes)\n'
                   'print("fleet-check: ok pandas.read_csv reads %%d files, numeric columns" %% (len(sys.argv) - 1))\n'
                   % cols)
            files = sorted(glob.glob(os.path.join(fleet, 'car*', '*.csv')))
            p = subprocess.run([py, '-c', chk] + files, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
            print(p.stdout.decode(errors='replace'), end='')
            if p.returncode != 0:
                bad('pandas does not read the CSV files as documented')
    if fails:
        print('fleet-check: FAILED (%d)' % fails)
        return 1
    print('fleet-check: PASS')
    return 0


if __name__ == '__main__':
    sys.exit(main())
