#!/usr/bin/env python3
"""A simulated chicane through gripd offline: gripsim drives its truth
vehicle through the scenario and writes the ESP frames; gripd replays them
and writes its estimate frames and, with --dump-estimates, the filter's own
values of every step. cantools decodes every estimate frame (gripd.dbc) and
each signal must equal the filter's value to within half its DBC factor (or
the field's end, where the value lies beyond it); status bits, E2E CRC and
alive counters are checked too, and the sideslip against the truth.

Usage: sim_check.py GRIPSIM GRIPD CONF GRIPD-DBC [SCENARIO]
"""
import math
import os
import re
import subprocess
import sys
import tempfile

import cantools

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'pylib'))
from gripd_testlib import e2e_crc  # noqa: E402

gripsim, gripd, conf, dbc_path = sys.argv[1:5]
scenario = sys.argv[5] if len(sys.argv) > 5 else 'chicane60'
db = cantools.database.load_file(dbc_path)
deg = 180.0 / math.pi
failures = []

with tempfile.TemporaryDirectory() as tmp:
    log, truth, out, est = (os.path.join(tmp, n) for n in ('esp.log', 'truth.csv', 'out.log', 'est.csv'))
    subprocess.run([gripsim, '-s', scenario, '--seed', '1', '-l', log, '-t', truth], check=True, timeout=300)
    r = subprocess.run([gripd, '--quiet', '--config', conf, '--dbc-input', dbc_path, '--dbc-output', dbc_path,
                        '--input', log, '--output', out, '--dump-estimates', est],
                       stderr=subprocess.PIPE, text=True, timeout=300)
    if r.returncode != 0:
        print(r.stderr)
        sys.exit('FAIL: gripd exited with %d' % r.returncode)
    with open(est) as f:
        head = f.readline().strip().split(',')
        steps = [dict(zip(head, map(float, l.split(',')))) for l in f]
    with open(truth) as f:
        th = f.readline().strip().split(',')
        truth_rows = [dict(zip(th, l.strip().split(','))) for l in f]
    with open(out) as f:
        lines = f.read().splitlines()


def t_us(text):
    s, frac = text.split('.')
    return int(s) * 1000000 + int(frac)


frames = {}   # t_us -> {message name: decoded}
last_ctr = {}
bad_crc = bad_ctr = 0
for line in lines:
    m = re.match(r'\((\d+\.\d{6})\) \S+ ([0-9A-F]{3})#([0-9A-F]{16})$', line)
    if not m:
        failures.append('not a candump line: %r' % line)
        continue
    t, fid, data = t_us(m.group(1)), int(m.group(2), 16), bytes.fromhex(m.group(3))
    msg = db.get_message_by_frame_id(fid)
    if e2e_crc(data, fid) != data[0]:
        bad_crc += 1
    ctr = data[1] & 0x0F
    if fid in last_ctr and ctr != (last_ctr[fid] + 1) % 16:
        bad_ctr += 1
    last_ctr[fid] = ctr
    frames.setdefault(t, {})[msg.name] = db.decode_message(fid, data, decode_choices=False)

# signal -> (value from the step row, factor, minimum, maximum)
def expect(row):
    fy = [row['fy11_n'], row['fy12_n'], row['fy21_n'], row['fy22_n']]
    fysd = [row['fy_sd11_n'], row['fy_sd12_n'], row['fy_sd21_n'], row['fy_sd22_n']]
    e = {('GRIPD_SIDESLIP', 'GRIPD_SS_BETA'): row['beta_rad'] * deg,
         ('GRIPD_SIDESLIP', 'GRIPD_SS_BETA_SD'): row['beta_sd_rad'] * deg,
         ('GRIPD_SIDESLIP', 'GRIPD_SS_MU'): row['mu'],
         ('GRIPD_SIDESLIP', 'GRIPD_SS_MU_SD'): row['mu_sd'],
         ('GRIPD_SIDESLIP', 'GRIPD_SS_NIS'): row['nis'],
         ('GRIPD_FORCES_SD', 'GRIPD_FYSD_VG'): row['vg_mps'] * 3.6}
    for i, w in enumerate(('11', '12', '21', '22')):
        e[('GRIPD_FORCES', 'GRIPD_FY_' + w)] = fy[i]
        e[('GRIPD_FORCES_SD', 'GRIPD_FYSD_' + w)] = fysd[i]
    # honest mu and what was learned
    e[('GRIPD_FRICTION', 'GRIPD_MU_USED')] = row['mu_used']
    e[('GRIPD_FRICTION', 'GRIPD_FR_C_FRONT')] = row['c_front']
    e[('GRIPD_FRICTION', 'GRIPD_FR_C_FRONT_SD')] = row['c_front_sd']
    e[('GRIPD_FRICTION', 'GRIPD_FR_C_REAR')] = row['c_rear']
    e[('GRIPD_FRICTION', 'GRIPD_FR_C_REAR_SD')] = row['c_rear_sd']
    e[('GRIPD_LEARN', 'GRIPD_LRN_YAW_ZERO')] = row['yaw_zero_rps'] * deg
    e[('GRIPD_LEARN', 'GRIPD_LRN_STEER_ZERO')] = row['steer_zero_rad'] * deg
    e[('GRIPD_LEARN', 'GRIPD_LRN_AY_ZERO')] = row['ay_zero_mps2']
    e[('GRIPD_LEARN', 'GRIPD_LRN_AY_GAIN')] = row['ay_gain']
    return e


# Every message gripd sends, one frame each per step.
OUTPUTS = (('GRIPD_SIDESLIP', 'SS'), ('GRIPD_FORCES', 'FY'), ('GRIPD_FORCES_SD', 'FYSD'),
           ('GRIPD_FRICTION', 'FR'), ('GRIPD_LEARN', 'LRN'))


worst = {}
compared = 0
status_bad = 0
for row in steps:
    t = int(row['t_us'])
    got = frames.get(t)
    if not got or len(got) != len(OUTPUTS):
        failures.append('step at %d us: %d estimate frames' % (t, len(got or {})))
        continue
    for (mname, sname), value in expect(row).items():
        sig = db.get_message_by_name(mname).get_signal_by_name(sname)
        lo = sig.minimum if sig.minimum is not None else -math.inf
        hi = sig.maximum if sig.maximum is not None else math.inf
        want = min(max(value, lo), hi)
        diff = abs(got[mname][sname] - want)
        worst[sname] = max(worst.get(sname, 0.0), diff / sig.scale)
        if diff > 0.5 * sig.scale + 1e-9:
            failures.append('%s at %d us: frame %.6g, filter %.9g' % (sname, t, got[mname][sname], value))
        compared += 1
    st = int(row['status'])
    for mname, p in OUTPUTS:
        bits = [got[mname]['GRIPD_%s_%s' % (p, b)] for b in ('VALID', 'MU_OBSERVABLE', 'INPUT_DEGRADED', 'FILTER_RESET')]
        if bits != [(st >> i) & 1 for i in range(4)]:
            status_bad += 1
    # status bits 4 and 5: MU_GATED and LEARNING, in GRIPD_FRICTION
    if [got['GRIPD_FRICTION'][b] for b in ('GRIPD_FR_MU_GATED', 'GRIPD_FR_LEARNING')] != \
            [(st >> 4) & 1, (st >> 5) & 1]:
        status_bad += 1

print('%s: %d steps, %d estimate frames, %d signal values compared' % (scenario, len(steps), len(lines), compared))
print('largest |frame - filter| in units of the DBC factor: ' +
      ', '.join('%s %.3f' % (k[6:], v) for k, v in sorted(worst.items())))
print('status bits differing: %d, bad CRC: %d, alive counter out of sequence: %d' % (status_bad, bad_crc, bad_ctr))
if status_bad or bad_crc or bad_ctr:
    failures.append('status/CRC/counter errors')
if len(steps) < 0.9 * len(truth_rows):
    failures.append('%d steps for %d trigger frames' % (len(steps), len(truth_rows)))

# The sideslip in the frames against the truth, on VALID frames.
truth_at = {t_us(r['time']): float(r['beta_rad']) * deg for r in truth_rows}
errs = [frames[int(r['t_us'])]['GRIPD_SIDESLIP']['GRIPD_SS_BETA'] - truth_at[int(r['t_us'])]
        for r in steps if int(r['t_us']) in truth_at and int(r['status']) & 1]
peak = max(abs(v) for v in truth_at.values())
rms = math.sqrt(sum(e * e for e in errs) / max(1, len(errs)))
print('beta from the frames vs truth on %d VALID steps: RMS %.3f deg, max %.3f deg (truth peak %.2f deg)'
      % (len(errs), rms, max(abs(e) for e in errs), peak))
if not errs or rms > 0.5 * peak:
    failures.append('beta RMS error %.3f deg against a truth peak of %.2f deg' % (rms, peak))

for f in failures[:20]:
    print('FAIL: ' + f)
if failures:
    sys.exit(1)
print('sim_check: PASS')
