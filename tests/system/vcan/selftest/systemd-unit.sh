# systemd-guest.sh self-test (guest script): systemd is PID 1, the unit
# installed before boot ran, networkd brought up vcan0, and SocketCAN works
# under systemd (vcan_probe), also in the sandbox gripd.service is meant to
# have (no capabilities, dynamic user, read-only system, AF_CAN + AF_UNIX).
fail() { echo "selftest: FAIL: $*"; exit 1; }
[ "$(cat /proc/1/comm)" = systemd ] || fail "PID 1 is $(cat /proc/1/comm), not systemd"
state=$(systemctl is-system-running --wait)
echo "selftest: system state: $state"
case $state in running|degraded) ;; *) fail "system state $state" ;; esac
[ "$state" = running ] || systemctl --failed --no-pager
systemctl enable gripd-selftest.service >/dev/null 2>&1 || fail "cannot enable the unit"
systemctl start gripd-selftest.service || fail "the unit did not start"
[ "$(systemctl is-active gripd-selftest.service)" = active ] || fail "the unit is not active"
grep -q 'under systemd' /run/gripd-selftest || fail "the unit's output is missing"
echo "selftest: unit: $(cat /run/gripd-selftest)"
networkctl --no-pager list vcan0 | grep -q 'vcan0.*configured' || { networkctl --no-pager list; fail "networkd did not configure vcan0"; }
echo "selftest: networkd: $(networkctl --no-pager list vcan0 | grep vcan0)"
./vcan_probe -i vcan0 -n 200 -e || fail "vcan_probe under systemd"
echo "selftest: vcan_probe in a sandboxed transient unit"
out=$(systemd-run --wait --pipe --quiet -p DynamicUser=yes -p ProtectSystem=strict -p ProtectHome=yes \
	-p PrivateTmp=yes -p PrivateDevices=yes -p NoNewPrivileges=yes -p CapabilityBoundingSet= \
	-p RestrictAddressFamilies="AF_CAN AF_UNIX" -p SystemCallFilter=@system-service \
	-p MemoryDenyWriteExecute=yes \
	/bin/sh -c "id -u; touch /etc/gripd-probe 2>/dev/null && echo writable; $GRIPD_GUEST_DIR/vcan_probe -i vcan0 -n 50 -e" 2>&1) ||
	{ echo "$out"; fail "vcan_probe in the sandbox"; }
echo "$out" | sed 's/^/  sandbox: /'
echo "$out" | grep -q '^writable' && fail "the sandbox let the unit write /etc"
[ "$(echo "$out" | head -n 1)" != 0 ] || fail "the sandboxed unit ran as root"
echo "$out" | grep -q 'vcan_probe: PASS' || fail "vcan_probe did not pass in the sandbox"
systemd-analyze 2>&1 | head -n 1
echo "selftest: systemd guest PASS"
