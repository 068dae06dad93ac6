#!/bin/sh
# Runs inside the systemd guest (tests/system/vcan/systemd-guest.sh --bare): gripd as
# installed by `cmake --install` (unit, program, DBC, example configuration,
# networkd files put where docs/deploy.md says), on the vcan0 that
# systemd-networkd brought up from 80-vcan0.netdev/.network. Checks, in order:
#   networkd read our .netdev/.network (and the can0 example) without a word;
#   `systemctl enable --now gripd` reaches READY (ActiveState=active);
#   the sandbox took: not root, no capabilities, no_new_privs, seccomp;
#   with gripsim sending the ESP frames, estimate frames arrive, some VALID;
#   frozen with SIGSTOP, gripd is killed by the watchdog and restarted, and
#   serves estimates again (the time to restart is printed);
#   SIGHUP reloads; the real-time drop-in gives SCHED_FIFO; stop is clean;
#   what was learned is in /var/lib/gripd/learned.state (StateDirectory=),
#   a restart starts from it, and systemctl clean --what=state forgets it.
# Environment: GRIPD_EST_IDS (the estimate frames' ids), GRIPD_VALID_BIT.
set -u
cd "$GRIPD_GUEST_DIR" || exit 125
ids=${GRIPD_EST_IDS:?}
vbit=${GRIPD_VALID_BIT:?}
failed=0
fail() { echo "deploy-guest: FAIL: $*"; failed=1; }
note() { echo "deploy-guest: $*"; }
up() { cut -d' ' -f1 /proc/uptime; }
dt() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.2f", b - a }'; }
prop() { systemctl show -p "$1" --value gripd.service; }
journal() { journalctl -b -u gripd.service --no-pager -o cat 2>&1 | tail -n "${1:-30}"; }
finish() {
	[ -z "${sim:-}" ] || kill "$sim" 2>/dev/null
	if [ $failed = 0 ]; then note "PASS"; exit 0; fi
	note "gripd's journal:"; journal 40
	exit 1
}
# count SECONDS: estimate frames seen on vcan0 in that time -> $frames $valid
count() {
	out=$(./can_count vcan0 "$1" "$vbit" $ids) || { fail "can_count: $out"; frames=0; valid=0; return; }
	frames=$(echo "$out" | awk '$1 == "total" { print $3 }')
	valid=$(echo "$out" | awk '$1 == "total" { print $5 }')
	echo "$out" | sed 's/^/deploy-guest:   /'
}
# wait_active SECONDS OLDPID: until gripd is active with a main PID other
# than OLDPID (0: any); returns 1 on timeout.
wait_active() {
	n=0
	while :; do
		p=$(prop MainPID)
		if [ "$(prop ActiveState)" = active ] && [ "$p" != 0 ] && [ "$p" != "$2" ]; then return 0; fi
		n=$((n + 1))
		[ $n -le $(($1 * 20)) ] || return 1
		sleep 0.05
	done
}

note "systemd $(systemctl --version | head -n 1 | cut -d' ' -f2), kernel $(uname -r)"

# --- networkd and our .netdev/.network ---------------------------------------
ip -d link show vcan0 | grep -q 'vcan' || fail "vcan0 is not a vcan interface"
nw=$(networkctl status vcan0 --no-pager 2>&1)
echo "$nw" | grep -q '80-vcan0.network' || fail "vcan0 is not configured by 80-vcan0.network: $nw"
echo "$nw" | grep -E 'State:|Network File:|Link File:' | sed 's/^ */deploy-guest:   /'
warn=$(journalctl -b -u systemd-networkd.service --no-pager -o cat 2>&1 |
	grep -iE 'unknown|ignoring|invalid|failed to parse|not a valid' || true)
[ -z "$warn" ] || fail "systemd-networkd complains about our files: $warn"

# --- enable and start: READY -------------------------------------------------
systemctl is-enabled gripd.service >/dev/null 2>&1 && fail "gripd.service enabled before we enabled it"
# Save the learned state every 2 s (10 min by default) to see the periodic save.
printf '\n[State]\nSaveInterval=2s\n' >>/etc/gripd/gripd.conf
t0=$(up)
systemctl enable --now gripd.service 2>&1 | sed 's/^/deploy-guest:   /'
t1=$(up)
if [ "$(prop ActiveState)" != active ]; then
	fail "gripd.service is $(prop ActiveState)/$(prop SubState) after enable --now (Result=$(prop Result))"
	finish
fi
note "READY: enable --now returned after $(dt "$t0" "$t1") s; ActiveState=active, status '$(prop StatusText)'"
journalctl -b --no-pager -o short-monotonic -u gripd.service 2>&1 | sed 's/^/deploy-guest:   journal: /'
ps_rss=$(awk '$1 == "VmRSS:" { print $2 " " $3 }' /proc/$(prop MainPID)/status)
note "gripd resident memory: $ps_rss"
[ "$(systemctl is-enabled gripd.service)" = enabled ] || fail "gripd.service is not enabled"
pid=$(prop MainPID)
st=/proc/$pid/status
uid=$(awk '$1 == "Uid:" { print $2 }' "$st")
capeff=$(awk '$1 == "CapEff:" { print $2 }' "$st")
capbnd=$(awk '$1 == "CapBnd:" { print $2 }' "$st")
nnp=$(awk '$1 == "NoNewPrivs:" { print $2 }' "$st")
sec=$(awk '$1 == "Seccomp:" { print $2 }' "$st")
note "gripd PID $pid: uid $uid, CapEff $capeff, CapBnd $capbnd, NoNewPrivs $nnp, Seccomp $sec"
[ "$uid" != 0 ] || fail "gripd runs as root"
[ "$capeff" = 0000000000000000 ] || fail "gripd has capabilities ($capeff)"
[ "$capbnd" = 0000000000000000 ] || fail "gripd's bounding set is not empty ($capbnd)"
[ "$nnp" = 1 ] || fail "no_new_privs is not set"
[ "$sec" = 2 ] || fail "no seccomp filter (Seccomp: $sec)"

# --- estimates -----------------------------------------------------------------
./gripsim --scenario circle --replay vcan0 >gripsim.log 2>&1 &
sim=$!
sleep 1
note "estimate frames in 4 s (ids $ids, VALID bit $vbit):"
count 4
[ "$frames" -ge 30 ] || fail "only $frames estimate frames in 4 s"
[ "$valid" -ge 1 ] || fail "no estimate frame marked VALID in 4 s"
kill -0 "$sim" 2>/dev/null || { fail "gripsim ended early"; cat gripsim.log; }
lst=/var/lib/gripd/learned.state
[ -f "$lst" ] || fail "no periodic save of $lst within 5 s (SaveInterval=2s)"

# --- the watchdog: freeze gripd -------------------------------------------------
wd=$(prop WatchdogUSec)
note "watchdog $wd; freezing PID $pid with SIGSTOP"
ts=$(up)
kill -STOP "$pid"
if wait_active 60 "$pid"; then
	tr=$(up)
	restart=$(dt "$ts" "$tr")
	note "WATCHDOG-RESTART: $restart s from SIGSTOP to the new gripd's READY (PID $(prop MainPID), NRestarts=$(prop NRestarts))"
else
	fail "gripd was not restarted within 60 s of SIGSTOP ($(prop ActiveState)/$(prop SubState), Result=$(prop Result))"
	finish
fi
# Where the time went, from the journal (monotonic seconds since boot, the
# clock of /proc/uptime): detection, kill, restart delay, gripd's start-up.
jm=$(journalctl -b --no-pager -o short-monotonic -u gripd.service 2>&1)
at() { echo "$jm" | grep -F "$1" | tail -n 1 | sed -n 's/^\[ *\([0-9.]*\)\].*/\1/p'; }
t_wd=$(at 'Watchdog timeout'); t_exit=$(at 'Main process exited'); t_start=$(at 'Started gripd'); t_begin=$(at 'Starting gripd')
if [ -n "$t_wd" ] && [ -n "$t_exit" ] && [ -n "$t_start" ] && [ -n "$t_begin" ]; then
	note "WATCHDOG-BREAKDOWN: SIGSTOP->READY $(dt "$ts" "$t_start") s by the journal: SIGSTOP->timeout $(dt "$ts" "$t_wd") s, timeout->exit $(dt "$t_wd" "$t_exit") s, exit->restart $(dt "$t_exit" "$t_begin") s, start->READY $(dt "$t_begin" "$t_start") s"
else
	note "journal timestamps not found for the breakdown"
fi
[ "$(prop NRestarts)" = 1 ] || fail "NRestarts is $(prop NRestarts), expected 1"
journal 200 | grep -q 'Watchdog timeout' || fail "the journal does not say 'Watchdog timeout'"
journal 200 | grep -E 'Watchdog timeout|killed|Scheduled restart' | sed 's/^/deploy-guest:   journal: /'
[ ! -d "/proc/$pid" ] || fail "the frozen gripd (PID $pid) is still there"
note "estimate frames in 3 s after the restart:"
count 3
[ "$frames" -ge 20 ] || fail "only $frames estimate frames after the restart"

# --- SIGHUP reload ---------------------------------------------------------------
pid=$(prop MainPID)
systemctl kill -s HUP gripd.service
sleep 2
[ "$(prop MainPID)" = "$pid" ] && [ "$(prop ActiveState)" = active ] || fail "gripd did not survive SIGHUP"
journal 20 | grep -q 'reloaded' || fail "the journal does not say the configuration was reloaded"
# The journal files gripd's lines at the priority of their "<N>" prefix, which
# gripd writes because its stderr is the journal ($JOURNAL_STREAM): the
# reload is a notice, and no line shows the prefix itself.
if journalctl -b -u gripd.service -p notice..notice --no-pager -o cat 2>&1 | grep -q 'SIGHUP: .* reloaded'; then
	note "JOURNAL-PRIORITY: the reload message is filed at priority notice (5)"
else
	fail "the reload message is not at priority notice in the journal: gripd did not see its stderr as the journal"
fi
! journal 400 | grep -q '^<[0-7]>' || fail "a journal line shows a '<N>' prefix: $(journal 400 | grep -m 1 '^<[0-7]>')"

# --- the real-time drop-in ----------------------------------------------------------
mkdir -p /etc/systemd/system/gripd.service.d
cp realtime.conf.example /etc/systemd/system/gripd.service.d/realtime.conf
systemctl daemon-reload
systemctl restart gripd.service
if wait_active 30 0; then
	pid=$(prop MainPID)
	pol=$(chrt -p "$pid" 2>&1)
	note "with realtime.conf: $(echo "$pol" | tr '\n' ';')"
	echo "$pol" | grep -q 'SCHED_FIFO' || fail "the real-time drop-in did not give SCHED_FIFO"
	echo "$pol" | grep -q 'priority: 40' || fail "the real-time drop-in did not give priority 40"
	count 2
	[ "$frames" -ge 10 ] || fail "only $frames estimate frames under SCHED_FIFO"
else
	fail "gripd did not start with the real-time drop-in ($(prop ActiveState), Result=$(prop Result))"
fi

# --- stop -------------------------------------------------------------------------------
systemctl stop gripd.service
[ "$(prop ActiveState)" = inactive ] || fail "gripd is $(prop ActiveState) after stop"
[ "$(prop Result)" = success ] || fail "stop ended with Result=$(prop Result)"
journal 30 | grep -q 'stopping' || fail "gripd did not log that it stops"

# --- the learned state: StateDirectory=, written at reload and stop ------------
if [ -f "$lst" ] && head -n 1 "$lst" | grep -qx 'gripd-learned 1'; then
	note "state file $lst: $(wc -l <"$lst") lines, $(stat -c '%U %a' "$(readlink -f "$lst")")"
else
	fail "no state file $lst after stop"
fi
journal 400 | grep -q "state file $lst: none yet, starting from the configured values" ||
	fail "the first start did not say it had no state file yet"
journal 400 | grep -q "state file $lst: starting from what was learned" ||
	fail "no start (watchdog restart, SIGHUP, restart) began from what was learned"
journal 400 | grep -F "state file $lst" | tail -n 1 | cut -c1-200 | sed 's/^/deploy-guest:   journal: /'
systemctl clean --what=state gripd.service || fail "systemctl clean --what=state gripd failed"
[ ! -e "$lst" ] || fail "$lst is still there after systemctl clean --what=state"
finish
