#!/usr/bin/env python3
"""Judges the vcan bench's runs on the host (tests/system/hil).

Reads the console of a bench run (tests/system/hil/bench-guest.sh, in the QEMU guest
or on the host): per run a "HIL-RUN" line, the recorder's "HIL-RECORDER"
summary, gripd's exit status and the marker-delimited dumps of the recorded
candump log and gripd's log. Regenerates each run's ESP log and truth with
the same gripsim binary and arguments (deterministic for a seed), checks that
the bus carried exactly gripsim's frames, decodes gripd's estimate frames
with cantools and judges:

  nominal   one estimate set follows every trigger frame; no dropped frame;
            beta, each Fy and mu against the truth after the first second
            (RMSE within the bench's limits), beside the same figures from
            gripd's offline mode on the same frames
  faults    VALID cleared (and INPUT_DEGRADED set) within the configured
            timeout of the last good input, no VALID estimate while an input
            is stale, VALID back within a second of the inputs' return

Usage: hil_check.py --console FILE --dbc DBC --gripsim GRIPSIM --gripd GRIPD
                    --conf CONF --work DIR
Exit status 0 when every run passed, 1 when one failed, 2 on a usage or
set-up error (a missing dump, a tool that failed).
"""
import argparse
import base64
import gzip
import hashlib
import math
import os
import re
import subprocess
import sys

import cantools

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', 'pylib'))
from gripd_testlib import e2e_crc  # noqa: E402

TRIGGER = 0x0B1
ESP_IDS = (0x0B0, 0x0B1, 0x0B2)
EST_IDS = (0x300, 0x301, 0x302)
CYCLE_US = 10000                 # ESP_DYNAMICS' GenMsgCycleTime, dbc/gripd.dbc
TIMEOUT_US = 4 * CYCLE_US        # TimeoutCycles=4 in tests/system/hil/gripd-hil.conf
RECOVER_LIMIT_US = 1000000       # VALID back within a second of the inputs' return
SETTLE_FROM_S = 1.0              # the accuracy targets count after the first second
START_UNANSWERED_MAX = 5         # triggers before gripd's first step (it needs every input once)

# The accuracy targets for the paper's chicane after the first second, and
# what this bench accepts from a real-time run. gripd does not meet every
# target offline (docs/accuracy.md): the limits are the offline
# figures measured with tests/system/hil/gripd-hil.conf plus a slack for a real-time
# run (kernel receive times instead of the log's, a few per cent), never
# looser than that; where gripd meets a target offline the target is the limit.
TARGETS = {'beta_deg': 0.3, 'fy11_n': 250.0, 'fy12_n': 250.0, 'fy21_n': 250.0, 'fy22_n': 250.0, 'mu': 0.07}
# Offline, tests/system/hil/gripd-hil.conf, seed 1 (measured 2026-12-17, mu's grid
# comparing the relaxed force with the relaxed curve, prior N(1.0, 1.0)):
# beta 0.071 deg, Fy 46.8 / 41.6 / 99.6 / 88.9 N, mu 0.152 (target 0.07
# missed over the whole run: on the 4.4 s of straight road before the course
# nothing tells mu and it sits at its prior's mean 0.74; 0.068 from the start
# of lateral excitation: docs/model.md, "Honest mu"). mu's limit: 0.152 + 10 %.
LIMITS = {'beta_deg': 0.3, 'fy11_n': 250.0, 'fy12_n': 250.0, 'fy21_n': 250.0, 'fy22_n': 250.0, 'mu': 0.167}
# live against offline on the recorded traffic: sets that may differ by more
# than one step of a signal's resolution (see same_as_offline)
LIVE_DIFFER_MAX = 3
# live against offline: RMSE of each quantity may differ by this share
LIVE_VS_OFFLINE = 0.10

FIELDS = [('beta_deg', 'GRIPD_SS_BETA', 'beta_rad', 180.0 / math.pi),
          ('fy11_n', 'GRIPD_FY_11', 'fy11_n', 1.0), ('fy12_n', 'GRIPD_FY_12', 'fy12_n', 1.0),
          ('fy21_n', 'GRIPD_FY_21', 'fy21_n', 1.0), ('fy22_n', 'GRIPD_FY_22', 'fy22_n', 1.0),
          ('mu', 'GRIPD_SS_MU', 'mu', 1.0)]
UNITS = {'beta_deg': 'deg', 'mu': ''}

LINE = re.compile(r'^\((\d+)\.(\d{6})\)\s+(\S+)\s+([0-9A-Fa-f]+)#([0-9A-Fa-f]*)\s*$')


class Fail(Exception):
    pass


def parse_log_lines(lines, path='-'):
    """candump -l lines: (t_us, id, data bytes, error frame)."""
    out = []
    for n, line in enumerate(lines, 1):
        if not line.startswith('('):
            continue
        m = LINE.match(line)
        if not m:
            raise Fail('%s:%d: not a candump -l line: %r' % (path, n, line))
        t = int(m.group(1)) * 1000000 + int(m.group(2))
        ident = int(m.group(4), 16)
        err = len(m.group(4)) == 8 and bool(ident & 0x20000000)
        out.append((t, ident & 0x1FFFFFFF, bytes.fromhex(m.group(5)), err))
    return out


def parse_log(path):
    with open(path) as f:
        return parse_log_lines(f, path)


def read_truth(path):
    rows = {}
    with open(path) as f:
        head = f.readline().strip().split(',')
        for line in f:
            v = line.strip().split(',')
            sec, usec = v[0].split('.')
            rows[int(sec) * 1000000 + int(usec)] = {k: float(x) for k, x in zip(head[1:], v[1:])}
    return rows


def e2e_ok(ident, data):
    """AUTOSAR profile 2 as DBC-SPEC.md agrees: CRC8H2F over bytes 1..7 and the
    data-ID byte (the low byte of the id) in byte 0."""
    return len(data) == 8 and e2e_crc(data, ident) == data[0]


def decode(db, ident, data):
    return db.decode_message(ident, data, decode_choices=False)


def status_of(sig):
    """The status bits of one decoded estimate frame (any of the three)."""
    out = {}
    for k, v in sig.items():
        for bit in ('VALID', 'MU_OBSERVABLE', 'INPUT_DEGRADED', 'FILTER_RESET'):
            if k.endswith('_' + bit) and not k.endswith('_' + bit + '_SD'):
                out[bit] = int(v)
    return out


def pair(frames):
    """The recorder's pairing (hil_recorder.c): sets of one frame per estimate
    id; a set answers the oldest waiting trigger; at the first set the
    triggers before the newest were never answered. Returns the sets as dicts
    (frames, trigger index or None) and the indices of unanswered triggers."""
    pending, sets, unanswered, cur = [], [], [], None
    trig_index = 0
    for t, ident, data, err in frames:
        if err:
            continue
        if ident == TRIGGER:
            pending.append((trig_index, t))
            trig_index += 1
            continue
        if ident not in EST_IDS:
            continue
        if cur is not None and ident in cur['frames']:
            cur['complete'] = False
            sets.append(cur)
            cur = None
        if cur is None:
            while pending and t - pending[0][1] > 1000000:
                unanswered.append(pending.pop(0)[0])
            if not sets:
                while len(pending) > 1:
                    unanswered.append(pending.pop(0)[0])
            cur = {'frames': {}, 't_first': t, 'trigger': None, 't_trigger': None, 'complete': False}
            if pending:
                cur['trigger'], cur['t_trigger'] = pending.pop(0)
        cur['frames'][ident] = (t, data)
        if len(cur['frames']) == len(EST_IDS):
            cur['complete'] = True
            cur['t_last'] = t
            sets.append(cur)
            cur = None
    if cur is not None:
        sets.append(cur)
    unanswered.extend(i for i, _ in pending)
    return sets, unanswered


def set_values(db, s):
    v = {}
    st = None
    for ident in EST_IDS:
        if ident in s['frames']:
            sig = decode(db, ident, s['frames'][ident][1])
            v.update(sig)
            fst = status_of(sig)
            if st is None:
                st = fst
            elif fst != st:
                raise Fail('estimate set at %.6f: the three frames disagree on the status bits (%s / %s)'
                           % (s['t_first'] / 1e6, st, fst))
    v['status'] = st or {}
    return v


def rmse(errs):
    return math.sqrt(sum(e * e for e in errs) / len(errs)) if errs else float('nan')


def accuracy(pairs):
    """pairs: (values, truth row) after the first second; RMSE and max |error| per field."""
    out = {}
    for name, sig, col, scale in FIELDS:
        e = [v[sig] - row[col] * scale for v, row in pairs]
        out[name] = (rmse(e), max(abs(x) for x in e) if e else float('nan'))
    return out


def fmt_acc(acc):
    return ', '.join('%s %.3f%s' % (k, acc[k][0], (' ' + UNITS.get(k, 'N')) if UNITS.get(k, 'N') else '')
                     for k, _, _, _ in FIELDS)


def run_tool(cmd, what):
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, universal_newlines=True)
    if p.returncode != 0:
        raise SystemExit('hil_check: error: %s failed (status %d): %s\n%s'
                         % (what, p.returncode, ' '.join(cmd), p.stderr[-2000:]))
    return p


def parse_console(path):
    """Runs in order: name, mode, gripsim args, recorder summary, gripd status, dumps."""
    runs, cur, dump = [], None, None
    with open(path, errors='replace') as f:
        for line in f:
            line = line.rstrip('\r\n')
            if dump is not None:
                if line.startswith('HIL-DUMP-END '):
                    raw = base64.b64decode(''.join(dump['lines']))
                    if hashlib.sha256(raw).hexdigest() != dump['sha']:
                        raise SystemExit('hil_check: error: the dump of %s/%s came back damaged (SHA-256 differs): '
                                         'a console message in the middle of it?' % (dump['run'], dump['file']))
                    cur['dumps'][dump['file']] = gzip.decompress(raw)
                    dump = None
                elif re.match(r'^[A-Za-z0-9+/=]+$', line):
                    dump['lines'].append(line)
                continue
            m = re.search(r'HIL-RUN (\S+) (replay|player) (.*)$', line)
            if m:
                cur = {'name': m.group(1), 'mode': m.group(2), 'args': m.group(3).split(),
                       'dumps': {}, 'recorder': None, 'gripd_status': None, 'text': []}
                runs.append(cur)
                continue
            if cur is None:
                continue
            m = re.search(r'HIL-DUMP-BEGIN (\S+) (\S+) ([0-9a-f]{64})', line)
            if m:
                dump = {'run': m.group(1), 'file': m.group(2), 'sha': m.group(3), 'lines': []}
                continue
            m = re.search(r'HIL-RECORDER (.*)$', line)
            if m:
                cur['recorder'] = dict(kv.split('=', 1) for kv in m.group(1).split())
                continue
            m = re.search(r'HIL-GRIPD \S+ status=(\d+)', line)
            if m:
                cur['gripd_status'] = int(m.group(1))
    return runs


class Run:
    def __init__(self, args, db, run):
        self.args, self.db, self.run = args, db, run
        self.name = run['name']
        self.dir = os.path.join(args.work, self.name)
        self.failures = []

    def say(self, msg):
        print('hil_check: %s: %s' % (self.name, msg))

    def check(self, ok, msg):
        if not ok:
            self.failures.append(msg)
            self.say('FAIL: ' + msg)

    def prepare(self):
        os.makedirs(self.dir, exist_ok=True)
        for need in ('rec.log', 'gripd.err'):
            if need not in self.run['dumps']:
                raise SystemExit('hil_check: error: run %s: no dump of %s on the console' % (self.name, need))
        if self.run['recorder'] is None:
            raise SystemExit('hil_check: error: run %s: no HIL-RECORDER summary on the console' % self.name)
        self.rec_path = os.path.join(self.dir, 'rec.log')
        with open(self.rec_path, 'wb') as f:
            f.write(self.run['dumps']['rec.log'])
        self.gripd_err = self.run['dumps']['gripd.err'].decode(errors='replace')
        with open(os.path.join(self.dir, 'gripd.err'), 'w') as f:
            f.write(self.gripd_err)
        self.sim_log = os.path.join(self.dir, 'sim.log')
        self.sim_csv = os.path.join(self.dir, 'sim.csv')
        run_tool([self.args.gripsim] + self.run['args'] + ['--log', self.sim_log, '--truth', self.sim_csv],
                 'gripsim (regenerating the run on the host)')
        self.rec = parse_log(self.rec_path)
        self.sim = parse_log(self.sim_log)
        self.truth = read_truth(self.sim_csv)
        self.r = self.run['recorder']
        self.emulated = self.r.get('emulated') == '1'

    def match_bus(self):
        """The recorded ESP frames are gripsim's, in order: each gets its sim time."""
        rec_esp = [(t, i, d) for t, i, d, e in self.rec if not e and i in ESP_IDS]
        sim_esp = [(t, i, d) for t, i, d, e in self.sim if not e and i in ESP_IDS]
        n = min(len(rec_esp), len(sim_esp))
        for k in range(n):
            if rec_esp[k][1:] != sim_esp[k][1:]:
                raise Fail('ESP frame %d on the bus (%03X#%s) is not gripsim\'s (%03X#%s)'
                           % (k, rec_esp[k][1], rec_esp[k][2].hex().upper(), sim_esp[k][1], sim_esp[k][2].hex().upper()))
        if len(rec_esp) != len(sim_esp):
            raise Fail('%d ESP frames recorded, gripsim sent %d' % (len(rec_esp), len(sim_esp)))
        self.esp = [(rt, st, i, d) for (rt, i, d), (st, _, _) in zip(rec_esp, sim_esp)]
        self.sim_t0 = sim_esp[0][0]
        # sim time -> bus time: the median offset (the replay sleeps to absolute times)
        offs = sorted(rt - st for rt, st, _, _ in self.esp)
        self.offset = offs[len(offs) // 2]
        jit = [abs(rt - st - self.offset) for rt, st, _, _ in self.esp]
        self.say('bus: %d ESP frames, exactly gripsim\'s; send jitter against the schedule median %.3f ms, max %.3f ms'
                 % (len(self.esp), sorted(jit)[len(jit) // 2] / 1e3, max(jit) / 1e3))
        self.trig_sim_t = [st for rt, st, i, d in self.esp if i == TRIGGER]

    def sets(self):
        sets, unanswered = pair(self.rec)
        self.all_sets, self.unanswered = sets, unanswered
        for s in sets:
            s['v'] = set_values(self.db, s)
            s['sim_t'] = self.trig_sim_t[s['trigger']] if s['trigger'] is not None else None
        return sets

    def common(self):
        r = self.r
        self.check(int(r['dropped']) == 0, 'the recorder\'s socket dropped %s frames (SO_RXQ_OVFL)' % r['dropped'])
        self.check(int(r['no_timestamp']) == 0, '%s frames without a kernel time stamp' % r['no_timestamp'])
        self.check(self.run['gripd_status'] == 0, 'gripd ended with status %s (0 expected after SIGTERM)'
                   % self.run['gripd_status'])
        m = re.search(r'counters: lines=\S* .*?frames_in=(\d+).*?error_frames=(\d+) bus_off=(\d+).*?send_dropped=(\d+) send_errors=(\d+)', self.gripd_err) or \
            re.search(r'counters:.*?frames_in=(\d+).*?error_frames=(\d+) bus_off=(\d+).*?send_dropped=(\d+) send_errors=(\d+)', self.gripd_err)
        self.check(m is not None, 'gripd printed no counters at exit')
        self.gripd_counters = None
        if m:
            self.gripd_counters = dict(zip(('frames_in', 'error_frames', 'bus_off', 'send_dropped', 'send_errors'),
                                           (int(x) for x in m.groups())))
            self.check(self.gripd_counters['send_dropped'] == 0 and self.gripd_counters['send_errors'] == 0,
                       'gripd could not send every frame: %s' % self.gripd_counters)
        self.same_as_offline()
        self.protection()
        lab = ' (measured under QEMU TCG emulation, not the product\'s latency)' if self.emulated else ''
        self.say('latency trigger -> first estimate frame: median %.3f ms, p99 %.3f ms, max %.3f ms%s'
                 % (float(r['lat_first_med_us']) / 1e3, float(r['lat_first_p99_us']) / 1e3,
                    float(r['lat_first_max_us']) / 1e3, lab))
        self.say('latency trigger -> complete estimate set: median %.3f ms, p99 %.3f ms, max %.3f ms%s'
                 % (float(r['lat_set_med_us']) / 1e3, float(r['lat_set_p99_us']) / 1e3,
                    float(r['lat_set_max_us']) / 1e3, lab))
        self.say('dropped frames: recorder %s (SO_RXQ_OVFL); gripd send_dropped %s'
                 % (r['dropped'], self.gripd_counters['send_dropped'] if self.gripd_counters else '?'))

    def protection(self):
        """Every estimate frame carries a good E2E profile 2 CRC and an alive
        counter one up from its message's previous frame."""
        bad_crc, bad_counter, last = 0, 0, {}
        for t, ident, data, err in self.rec:
            if err or ident not in EST_IDS:
                continue
            if not e2e_ok(ident, data):
                bad_crc += 1
            c = data[1] & 0x0F
            if ident in last and c != (last[ident] + 1) % 16:
                bad_counter += 1
            last[ident] = c
        self.say('estimate frames: %d with a bad CRC, %d with an alive counter out of sequence' % (bad_crc, bad_counter))
        self.check(bad_crc == 0 and bad_counter == 0, 'estimate frames with a bad CRC or counter')

    def same_as_offline(self):
        """gripd offline, fed the frames the bus carried with their kernel receive
        times (the recorder's and gripd's sockets share the time stamp), must
        answer every trigger with exactly the estimates gripd sent live."""
        inp = os.path.join(self.dir, 'bus-input.log')
        with open(self.rec_path) as f, open(inp, 'w') as g:
            for line in f:
                m = LINE.match(line)
                if m and (m.group(4).upper() in ('0B0', '0B1', '0B2') or len(m.group(4)) == 8):
                    g.write(line)
        out = os.path.join(self.dir, 'bus-offline.log')
        run_tool([self.args.gripd, '-q', '-c', self.args.conf, '--dbc-input', self.args.dbc,
                  '--dbc-output', self.args.dbc, '-r', inp, '-w', out], 'gripd offline on the recorded bus traffic')
        off = {}
        for t, ident, data, err in parse_log(out):
            off.setdefault(t, {})[ident] = data
        sets, _ = pair(self.rec)
        scale = {sig.name: sig.scale for m in self.db.messages for sig in m.signals}
        same = lsb = differ = missing = 0
        first = None
        for s in sets:
            if s['trigger'] is None:
                continue
            o = off.get(s['t_trigger'])
            if o is None:
                missing += 1
                first = first or 'no offline set for the trigger at %.6f' % (s['t_trigger'] / 1e6)
                continue
            exact, ok = True, True
            for ident, (t, data) in s['frames'].items():
                a = {k: v for k, v in decode(self.db, ident, data).items() if not k.endswith(('_CRC', '_COUNTER'))}
                b = {k: v for k, v in decode(self.db, ident, o[ident]).items() if not k.endswith(('_CRC', '_COUNTER'))} \
                    if ident in o else None
                if a == b:
                    continue
                exact = False
                # one step of the signal's resolution: the guest's libm is not the host's
                # (glibc picks exp/sin/atan by CPU features, and QEMU's CPU has no FMA)
                if b is None or a.keys() != b.keys() or status_of(a) != status_of(b) or \
                        any(abs(a[k] - b[k]) > 1.0001 * scale[k] for k in a):
                    ok = False
                    if first is None:
                        first = 'trigger at %.6f, 0x%03X: live %s, offline %s' % (s['t_trigger'] / 1e6, ident, a, b)
            same += exact
            lsb += ok and not exact
            differ += not ok
        self.say('live estimates against gripd offline on the recorded bus traffic (same frames, same kernel time '
                 'stamps): %d sets identical, %d within one step of a signal\'s resolution, %d differ, %d missing offline'
                 % (same, lsb, differ, missing))
        if differ:
            self.say('  first difference: ' + str(first))
        # gripd steps on CLOCK_MONOTONIC, carried over from the kernel's
        # CLOCK_REALTIME stamp by the frame's age (canio.c): +-1 us against the
        # stamp offline, which can flip a comparison that lands exactly on a
        # boundary (SettleTime=200ms after a reset, say). A few such sets are
        # explained by that; more are a fault of the live path.
        self.check(differ <= LIVE_DIFFER_MAX and missing == 0,
                   'gripd live differs from gripd offline on the same traffic in %d sets (at most %d allowed): %s'
                   % (differ, LIVE_DIFFER_MAX, first))

    def nominal(self):
        sets = self.sets()
        r = self.r
        n_trig = len(self.trig_sim_t)
        paired = [s for s in sets if s['trigger'] is not None]
        late = [i for i in self.unanswered if i >= START_UNANSWERED_MAX]
        self.say('%d trigger frames, %d estimate sets paired with one, %d unanswered (%d at the start, before '
                 'gripd\'s first step), %d heartbeats after the last trigger'
                 % (n_trig, len(paired), len(self.unanswered), len(self.unanswered) - len(late),
                    len(sets) - len(paired)))
        self.check(int(r['triggers']) == n_trig and int(r['sets']) == len(sets) and
                   int(r['unanswered']) + int(r['waiting']) == len(self.unanswered),
                   'the recorder\'s figures (%s triggers, %s sets, %s unanswered) differ from the log\'s (%d, %d, %d)'
                   % (r['triggers'], r['sets'], int(r['unanswered']) + int(r['waiting']), n_trig, len(sets),
                      len(self.unanswered)))
        self.check(not late, 'trigger frames without an estimate set after gripd\'s first step: %s' % late[:10])
        self.check(all(s['complete'] for s in sets), '%d estimate sets incomplete' % sum(not s['complete'] for s in sets))
        self.check(self.unanswered == list(range(len(self.unanswered))),
                   'the unanswered triggers are not the first ones: %s' % self.unanswered[:10])
        last_trig_t = max(t for t, i, d, e in self.rec if i == TRIGGER and not e)
        orphans = [s for s in sets if s['trigger'] is None]
        self.check(all(s['t_first'] > last_trig_t for s in orphans),
                   '%d estimate sets without a trigger during the run' % sum(s['t_first'] <= last_trig_t for s in orphans))
        self.check(all(not s['v']['status'].get('VALID') for s in orphans),
                   'a heartbeat after the trigger stopped carries VALID')
        after = [s for s in paired if (s['sim_t'] - self.sim_t0) / 1e6 >= SETTLE_FROM_S]
        invalid = [s for s in after if not s['v']['status'].get('VALID')]
        self.check(not invalid, '%d estimate sets after the first second without VALID (first at sim %.3f s)'
                   % (len(invalid), (invalid[0]['sim_t'] - self.sim_t0) / 1e6 if invalid else 0))
        live = accuracy([(s['v'], self.truth[s['sim_t']]) for s in after])
        off = self.offline()
        self.say('accuracy after the first second, RMSE (max |error|), live on the bus: ' + ', '.join(
            '%s %.3f (%.3f)' % (k, live[k][0], live[k][1]) for k, _, _, _ in FIELDS))
        self.say('accuracy after the first second, RMSE, gripd offline on the same frames: ' + ', '.join(
            '%s %.3f' % (k, off[k][0]) for k, _, _, _ in FIELDS))
        for k, _, _, _ in FIELDS:
            tgt = TARGETS[k]
            self.say('  %-8s live %8.3f  offline %8.3f  target %7.3f %s  bench limit %7.3f'
                     % (k, live[k][0], off[k][0], tgt, 'met' if off[k][0] <= tgt else 'MISSED offline', LIMITS[k]))
            self.check(live[k][0] <= LIMITS[k], '%s RMSE %.3f over the bench limit %.3f' % (k, live[k][0], LIMITS[k]))
            self.check(abs(live[k][0] - off[k][0]) <= LIVE_VS_OFFLINE * off[k][0] + 1e-3,
                       '%s RMSE live %.3f differs from offline %.3f by more than %.0f %%'
                       % (k, live[k][0], off[k][0], 100 * LIVE_VS_OFFLINE))

    def offline(self):
        out = os.path.join(self.dir, 'offline.log')
        run_tool([self.args.gripd, '-q', '-c', self.args.conf, '--dbc-input', self.args.dbc,
                  '--dbc-output', self.args.dbc, '-r', self.sim_log, '-w', out], 'gripd offline')
        by_t = {}
        for t, ident, data, err in parse_log(out):
            by_t.setdefault(t, {}).update(decode(self.db, ident, data))
        pairs = [(v, self.truth[t]) for t, v in sorted(by_t.items())
                 if t in self.truth and (t - self.sim_t0) / 1e6 >= SETTLE_FROM_S]
        return accuracy(pairs)

    def fault(self):
        """Times of a fault run: degraded, stale-free, recovered."""
        spec = [a for a in self.run['args'] if ':' in a][0]
        kind = spec.split(':')[0]
        f = spec.split(':')
        if kind == 'busoff':
            ids, t0, dur = ESP_IDS, float(f[1]), float(f[2])
        else:
            ids, t0, dur = (int(f[1], 16),), float(f[2]), float(f[3])
        # the log's clock starts at the first tick, the first ESP frame's (0 s)
        t0_us = self.sim_t0 + int(round(t0 * 1e6))
        good = [(rt, st, i) for rt, st, i, d in self.esp if i in ids and e2e_ok(i, d)]
        # the first input to go stale: the earliest of the faulted messages' last good frames
        last_good = min(max(rt for rt, st, i in good if st < t0_us and i == m) for m in ids)
        back = [rt for rt, st, i in good if st >= t0_us]
        first_back = min(back)
        # the inputs are back once every faulted message is good again
        back_all = max(min(rt for rt, st, i in good if st >= t0_us and i == m) for m in ids)
        est = sorted((t, ident, data) for t, ident, data, e in self.rec if not e and ident in EST_IDS)
        sts = [(t, status_of(decode(self.db, ident, data))) for t, ident, data in est]
        lat_p99 = float(self.r['lat_set_p99_us'])
        lat_max = float(self.r['lat_set_max_us'])
        # VALID is cleared at the first step after the timeout: timeout + one cycle, plus the latency
        allow_us = TIMEOUT_US + CYCLE_US + max(lat_max, 2000.0)
        deg = [t for t, s in sts if t > last_good and not s.get('VALID')]
        t_deg = deg[0] - last_good if deg else None
        degflag = [t for t, s in sts if t > last_good and s.get('INPUT_DEGRADED')]
        t_degflag = degflag[0] - last_good if degflag else None
        stale = [t for t, s in sts if last_good + allow_us < t < first_back and s.get('VALID')]
        rec_valid = [t for t, s in sts if t >= back_all and s.get('VALID')]
        t_rec = rec_valid[0] - back_all if rec_valid else None
        # a VALID frame between the return and recovery would be the filter's held state
        early = [t for t, s in sts if first_back <= t < (rec_valid[0] if rec_valid else first_back) and s.get('VALID')]
        err_frames = [(t, ident) for t, ident, data, e in self.rec if e]
        self.say('fault %s: the first stale input\'s last good frame (%s) at bus time +%.3f s; inputs back at +%.3f s (every message good again)'
                 % (spec, '/'.join('0x%03X' % i for i in ids), (last_good - self.rec[0][0]) / 1e6,
                    (back_all - self.rec[0][0]) / 1e6))
        lab = ' (under QEMU TCG emulation)' if self.emulated else ''
        self.say('  time to VALID cleared: %s after the last good frame (allowed: timeout %.0f ms + one cycle + the run\'s '
                 'maximum latency = %.1f ms)%s'
                 % ('%.1f ms' % (t_deg / 1e3) if t_deg is not None else 'never', TIMEOUT_US / 1e3, allow_us / 1e3, lab))
        self.say('  time to INPUT_DEGRADED: %s after the last good frame'
                 % ('%.1f ms' % (t_degflag / 1e3) if t_degflag is not None else 'never'))
        self.say('  VALID estimates while an input was stale: %d' % len(stale))
        self.say('  time to VALID again: %s after the inputs returned (limit 1000 ms)%s'
                 % ('%.1f ms' % (t_rec / 1e3) if t_rec is not None else 'never', lab))
        self.check(t_deg is not None and t_deg <= allow_us, 'VALID not cleared in time')
        self.check(t_degflag is not None and t_degflag <= allow_us, 'INPUT_DEGRADED not set in time')
        self.check(not stale, '%d estimate frames VALID on stale inputs (first at +%.3f s)'
                   % (len(stale), (stale[0] - self.rec[0][0]) / 1e6 if stale else 0))
        self.check(t_rec is not None and t_rec <= RECOVER_LIMIT_US, 'VALID not back within a second of the inputs')
        self.check(not early, '%d VALID frames after the inputs returned but before the filter recovered' % len(early))
        # one estimate set per good trigger after the first step, heartbeats only while the trigger is lost
        sets = self.sets()
        late = [i for i in self.unanswered if i >= START_UNANSWERED_MAX]
        self.check(not late, 'trigger frames without an estimate set after gripd\'s first step: %d' % len(late))
        orphan_in_run = [s for s in sets if s['trigger'] is None and s['t_first'] < first_back]
        self.say('  heartbeats (estimate sets without a trigger) during the fault: %d, none VALID: %s'
                 % (len(orphan_in_run), all(not s['v']['status'].get('VALID') for s in orphan_in_run)))
        self.check(all(not s['v']['status'].get('VALID') for s in sets if s['trigger'] is None),
                   'a heartbeat carries VALID')
        if kind == 'busoff':
            n_busoff = sum(1 for t, i in err_frames if i & 0x40)
            self.say('  error frames on the bus: %d (bus-off: %d); gripd received %s error frames, %s bus-off'
                     % (len(err_frames), n_busoff, self.gripd_counters['error_frames'] if self.gripd_counters else '?',
                        self.gripd_counters['bus_off'] if self.gripd_counters else '?'))
            self.check(n_busoff >= 1, 'no bus-off error frame on the bus')
            self.check(self.gripd_counters is not None and self.gripd_counters['bus_off'] >= 1 and
                       self.gripd_counters['error_frames'] == len(err_frames),
                       'gripd did not receive the error frames')
            t_err = min(t for t, i in err_frames if i & 0x40)
            if deg:
                self.say('  time to VALID cleared after the bus-off error frame: %.1f ms' % ((deg[0] - t_err) / 1e3))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--console', required=True)
    ap.add_argument('--dbc', required=True)
    ap.add_argument('--gripsim', required=True)
    ap.add_argument('--gripd', required=True)
    ap.add_argument('--conf', required=True)
    ap.add_argument('--work', required=True)
    ap.add_argument('--partial', action='store_true', help='judge the runs on the console, without requiring the nominal one')
    args = ap.parse_args()
    db = cantools.database.load_file(args.dbc)
    runs = parse_console(args.console)
    if not runs:
        raise SystemExit('hil_check: error: no HIL-RUN on the console: the bench did not run')
    failed = []
    for run in runs:
        r = Run(args, db, run)
        try:
            r.prepare()
            r.match_bus()
            r.common()
            if r.name == 'nominal':
                r.nominal()
            else:
                r.fault()
        except Fail as e:
            r.check(False, str(e))
        if r.failures:
            failed.append(r.name)
        print('hil_check: %s: %s' % (r.name, 'FAIL' if r.failures else 'PASS'))
    names = [r['name'] for r in runs]
    if 'nominal' not in names and not args.partial:
        failed.append('nominal (missing)')
    print('hil_check: runs %s: %s' % (', '.join(names), 'FAIL (%s)' % ', '.join(failed) if failed else 'PASS'))
    return 1 if failed else 0


if __name__ == '__main__':
    sys.exit(main())
