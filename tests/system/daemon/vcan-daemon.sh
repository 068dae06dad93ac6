# Guest script of the daemon_vcan test (POSIX sh; runs in the QEMU guest or
# on a host with vcan, see tests/system/vcan/guest.sh): gripd live on the CAN
# interface, exactly as deployed (own process, its configuration file,
# NOTIFY_SOCKET and WATCHDOG_USEC as systemd sets them), gripsim playing the
# ESP in real time, vcan_record listening to the estimates and to sd_notify.
# During the run: SIGUSR1 (counters), SIGHUP (reload: the estimator restarts
# and estimates go on), then SIGHUP with the configuration file broken (not
# reloaded: the running configuration goes on); SIGTERM at the end: exit
# status 0.
set -u
if="$GRIPD_CAN_IF"
emulated=
if [ "${GRIPD_GUEST_MODE:-}" = guest ]; then emulated=-e; fi
rm -f ready
cp gripd-sim.conf live.conf
./vcan_record -i "$if" -o estimates.log -n @gripd-vcan-test -w 400000 -t 60 -r 2 $emulated >record.out 2>&1 &
rec=$!
sleep 0.3
NOTIFY_SOCKET=@gripd-vcan-test WATCHDOG_USEC=400000 WATCHDOG_PID= \
	./gripd --config live.conf --dbc-input gripd.dbc --dbc-output gripd.dbc --interface "$if" 2>gripd.err &
gd=$!
i=0
while [ ! -e ready ] && [ $i -lt 100 ]; do sleep 0.1; i=$((i + 1)); done
[ -e ready ] || { echo "daemon_vcan: no READY=1 from gripd within 10 s"; cat gripd.err; exit 1; }
./gripsim -s chicane60 --seed 1 -r "$if" &
sim=$!
sleep 4
kill -USR1 $gd
kill -HUP $gd
sleep 2
printf '\n[Estimator]\nBogus=1\n' >>live.conf
kill -HUP $gd
wait $sim
sim_rc=$?
sleep 0.3
kill -TERM $gd
wait $gd
gd_rc=$?
wait $rec
rec_rc=$?
cat gripd.err
cat record.out
echo "daemon_vcan: gripsim exit $sim_rc, gripd exit $gd_rc, vcan_record exit $rec_rc"
status=0
[ $sim_rc -eq 0 ] || status=1
[ $gd_rc -eq 0 ] || { echo "daemon_vcan: FAIL: gripd exit status $gd_rc after SIGTERM"; status=1; }
[ $rec_rc -eq 0 ] || status=1
grep -q "SIGHUP: live.conf reloaded" gripd.err || { echo "daemon_vcan: FAIL: no reload message"; status=1; }
grep -q "^gripd: configuration error: live.conf:[0-9]*: unknown key 'Bogus' in \[Estimator\]" gripd.err &&
	grep -q "SIGHUP: live.conf not reloaded, keeping the running configuration" gripd.err ||
	{ echo "daemon_vcan: FAIL: no message for the failed reload"; status=1; }
grep -q "counters: $if rx_frames=" gripd.err || { echo "daemon_vcan: FAIL: no SocketCAN counters"; status=1; }
grep -q "SIGTERM: stopping" gripd.err || { echo "daemon_vcan: FAIL: no clean stop"; status=1; }
[ $status -eq 0 ] && echo "daemon_vcan: PASS"
exit $status
