#!/usr/bin/env python3
"""The real 2017 Toyota RAV4 recording through gripd offline: the decoded
inputs agree with the independent decodings on every frame, Toyota's
checksum passes on every protected frame, and the estimate frames
(decoded with cantools from gripd.dbc, their E2E CRC checked) stay finite and
plausible for highway driving: beta within +-1 deg, mu
declared not observable while the car drives straight.

Usage: rav4_check.py GRIPD CONF CAR-DBC GRIPD-DBC DATA-DIR
"""
import configparser
import math
import os
import re
import subprocess
import sys
import tempfile

import cantools

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'pylib'))
from gripd_testlib import e2e_crc  # noqa: E402

gripd, conf, car_dbc, gripd_dbc, data = sys.argv[1:6]
log = os.path.join(data, 'comma2k19_rav4_2018-08-02_seg40_can0.log')
truth_csv = os.path.join(data, 'comma2k19_rav4_seg40_groundtruth.csv')
kin_csv = os.path.join(data, 'comma2k19_rav4_seg40_kinematics_decoded.csv')
failures = []


def fail(msg):
    failures.append(msg)
    print('FAIL: ' + msg)


def tol_of(text):
    """Half a unit in the last digit the CSV printed."""
    d = len(text.split('.')[1]) if '.' in text else 0
    return 0.5 * 10.0 ** -d + 1e-9


def t_us(text):
    sec, frac = text.split('.')
    return int(sec) * 1000000 + int(frac.ljust(6, '0')[:6])


def read_csv(path):
    with open(path) as f:
        head = f.readline().strip().split(',')
        return [dict(zip(head, line.strip().split(','))) for line in f if line.strip()]


# The configuration's Invert= per input: the dump is in ISO 8855 (the CSVs
# are in the car's own signs).
cp = configparser.ConfigParser(strict=False, interpolation=None, inline_comment_prefixes=None)
cp.optionxform = str
cp.read(conf)
def sign(section):
    inv = cp.get(section, 'Invert', fallback='no').strip().lower() in ('yes', 'true', '1', 'on')
    return -1.0 if inv else 1.0


with tempfile.TemporaryDirectory() as tmp:
    out_log = os.path.join(tmp, 'estimates.log')
    inputs = os.path.join(tmp, 'inputs.csv')
    estimates = os.path.join(tmp, 'estimates.csv')
    run = subprocess.run([gripd, '--config', conf, '--dbc-input', car_dbc, '--dbc-output', gripd_dbc,
                          '--input', log, '--output', out_log, '--dump-inputs', inputs,
                          '--dump-estimates', estimates],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=300)
    if run.returncode != 0:
        print(run.stderr)
        sys.exit('FAIL: gripd exited with %d' % run.returncode)
    stderr = run.stderr
    dumped = {}
    for row in read_csv(inputs):
        dumped.setdefault(row['input'], {})[int(row['t_us'])] = float(row['value'])
    est_rows = read_csv(estimates)
    with open(out_log) as f:
        out_lines = f.read().splitlines()

# 1. Inputs against the independent decodings, frame by frame.
deg = 180.0 / math.pi
checks = [  # (dump input, csv rows, time column, value column, SI -> csv unit, section)
    ('WheelSpeedFL', 'truth', 't_wheel', 'wheel_fl_mps', 1.0, 'WheelSpeedFL'),
    ('WheelSpeedFR', 'truth', 't_wheel', 'wheel_fr_mps', 1.0, 'WheelSpeedFR'),
    ('WheelSpeedRL', 'truth', 't_wheel', 'wheel_rl_mps', 1.0, 'WheelSpeedRL'),
    ('WheelSpeedRR', 'truth', 't_wheel', 'wheel_rr_mps', 1.0, 'WheelSpeedRR'),
    ('SteeringWheelAngle', 'truth', 't_steer', 'steer_deg', deg, 'SteeringWheelAngle'),
    ('YawRate', 'kin', 't', 'yaw_rate_degps', deg, 'YawRate'),
    ('AccelY', 'kin', 't', 'accel_y_mps2', 1.0, 'AccelY'),
    ('AccelX', 'kin', 't', 'accel_x_mps2', 1.0, 'AccelX'),
]
tables = {'truth': read_csv(truth_csv), 'kin': read_csv(kin_csv)}
for name, table, tcol, vcol, unit, section in checks:
    got = dumped.get(name, {})
    s = sign(section)
    n = worst = 0
    worst_excess = -1.0
    for row in tables[table]:
        t = t_us(row[tcol])
        want = float(row[vcol])
        if t not in got:
            fail('%s: no decoded value for the frame at %s' % (name, row[tcol]))
            continue
        value = s * got[t] * unit
        diff = abs(value - want)
        worst = max(worst, diff)
        worst_excess = max(worst_excess, diff - tol_of(row[vcol]))
        n += 1
    if worst_excess > 0:
        fail('%s: differs from %s by %.6g (more than the CSV\'s rounding)' % (name, vcol, worst))
    extra = len(got) - n
    print('%-19s %5d frames compared with %s, max difference %.3g (each row within its printed precision; first row %.3g), %d extra'
          % (name, n, vcol, worst, tol_of(tables[table][0][vcol]), extra))
    if n != len(tables[table]) or n == 0:
        fail('%s: %d of %d frames compared' % (name, n, len(tables[table])))

# 2. Toyota's checksum on every protected message: no rejection at all.
for msg in ('KINEMATICS', 'STEER_ANGLE_SENSOR'):
    if cp.get('Message ' + msg, 'E2E', fallback='none').strip() != 'toyota':
        fail('%s is not configured with E2E=toyota' % msg)
    m = re.search(r'message %s: frames=(\d+) accepted=(\d+) .*crc=(\d+) ' % msg, stderr)
    if not m:
        fail('no counters for %s' % msg)
        continue
    frames, accepted, crc = map(int, m.groups())
    print('%-19s %5d frames, %d accepted, %d checksum rejections' % (msg, frames, accepted, crc))
    if frames != 4974 or accepted != frames or crc != 0:
        fail('%s: frames=%d accepted=%d crc=%d' % (msg, frames, accepted, crc))
m = re.search(r'counters: lines=\d+ .* rejected=(\d+) input_rejected=(\d+)', stderr)
if not m or m.group(1) != '0' or m.group(2) != '0':
    fail('rejections in the counters: %s' % (m.group(0) if m else 'none found'))

# 3. The estimate frames, decoded by cantools.
db = cantools.database.load_file(gripd_dbc)
data_id = {}
for sec in cp.sections():
    if sec.startswith('Output '):
        data_id[db.get_message_by_name(sec[7:]).frame_id] = int(cp.get(sec, 'DataID'), 0)


ss = []
bad_crc = 0
ts_of_trigger = set(t_us(r['t']) for r in tables['kin'])
off_trigger = 0
for line in out_lines:
    m = re.match(r'\((\d+\.\d{6})\) (\S+) ([0-9A-F]{3})#([0-9A-F]*)$', line)
    if not m:
        fail('not a candump line: %r' % line)
        continue
    t, iface, fid, payload = m.group(1), m.group(2), int(m.group(3), 16), bytes.fromhex(m.group(4))
    if t_us(t) not in ts_of_trigger:
        off_trigger += 1
    if e2e_crc(payload, data_id[fid]) != payload[0]:
        bad_crc += 1
    dec = db.decode_message(fid, payload, decode_choices=False)
    if fid == db.get_message_by_name('GRIPD_SIDESLIP').frame_id:
        ss.append((t_us(t), dec))
print('estimate frames     %5d lines (%d GRIPD_SIDESLIP), %d with a bad CRC, %d not at a trigger time'
      % (len(out_lines), len(ss), bad_crc, off_trigger))
if bad_crc:
    fail('%d estimate frames with a bad CRC' % bad_crc)
if off_trigger:
    fail('%d estimate frames not stamped with a KINEMATICS frame time' % off_trigger)
if len(ss) < 4900:
    fail('only %d GRIPD_SIDESLIP frames for 4974 trigger frames' % len(ss))

kin_at = {t_us(r['t']): r for r in tables['kin']}
valid = [(t, d) for t, d in ss if d['GRIPD_SS_VALID'] == 1]
betas = [d['GRIPD_SS_BETA'] for t, d in valid]
straight = [(t, d) for t, d in ss if abs(float(kin_at[t]['yaw_rate_degps'])) < 1.0
            and abs(float(kin_at[t]['accel_y_mps2'])) < 0.5]
obs_straight = sum(1 for t, d in straight if d['GRIPD_SS_MU_OBSERVABLE'] == 1)
obs_all = sum(1 for t, d in ss if d['GRIPD_SS_MU_OBSERVABLE'] == 1)
print('VALID               %5d of %d frames (%.1f %%)' % (len(valid), len(ss), 100.0 * len(valid) / max(1, len(ss))))
print('beta (valid frames) %+.3f .. %+.3f deg' % (min(betas), max(betas)))
print('mu observable       %d of %d frames (%.2f %%); driving straight (|yaw rate| < 1 deg/s, |ay| < 0.5 m/s^2): %d of %d'
      % (obs_all, len(ss), 100.0 * obs_all / max(1, len(ss)), obs_straight, len(straight)))
if len(valid) < 0.95 * len(ss):
    fail('VALID on only %d of %d frames' % (len(valid), len(ss)))
if not betas or min(betas) < -1.0 or max(betas) > 1.0:
    fail('beta outside +-1 deg')
if obs_straight != 0:
    fail('mu declared observable on %d frames while driving straight' % obs_straight)
for row in est_rows:
    for k, v in row.items():
        if not math.isfinite(float(v)):
            fail('non-finite %s at %s' % (k, row['t_us']))
            break
# Speed over ground against the car's own speed.
speed_at = {t_us(r['t_speed']): float(r['speed_mps']) for r in tables['truth']}
vg = [(int(r['t_us']), float(r['vg_mps'])) for r in est_rows]
pairs = []
ts_speed = sorted(speed_at)
import bisect
for t, v in vg:
    i = bisect.bisect_right(ts_speed, t) - 1
    if i >= 0:
        pairs.append(abs(v - speed_at[ts_speed[i]]))
print('speed over ground   max |vg - car speed| %.3f m/s over %d steps' % (max(pairs), len(pairs)))
if max(pairs) > 1.0:
    fail('speed over ground off the car\'s speed by %.3f m/s' % max(pairs))

if failures:
    print('rav4_check: %d failures' % len(failures))
    sys.exit(1)
print('rav4_check: PASS')
