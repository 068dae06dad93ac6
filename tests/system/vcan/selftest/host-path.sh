# guest.sh self-test of the host fast path, run inside the guest (which has
# real vcan): guest.sh there must take its host path, first on the vcan0 it
# finds, then on one it creates itself (and deletes afterwards).
# busybox has no flock: a stand-in that only succeeds (this guest runs one
# test at a time, so there is nothing to serialise here).
set -e
export VCAN_PROBE_EMULATED=1
mkdir -p shim && printf '#!/bin/sh\nexit 0\n' >shim/flock && chmod +x shim/flock
export PATH="$PWD/shim:$PATH"
echo "selftest: host path on an existing vcan0"
./bash ./guest.sh --mode host --cache /tmp/cache --timeout 60 --file ./vcan_probe -- ./probe.sh
ip link del dev vcan0
echo "selftest: auto mode, no vcan0: guest.sh must create it, and delete it afterwards"
./bash ./guest.sh --cache /tmp/cache --timeout 60 --file ./vcan_probe --env VCAN_PROBE_FRAMES=50 -- ./probe.sh
if [ -e /sys/class/net/vcan0 ]; then echo "selftest: FAIL: vcan0 left behind"; exit 1; fi
echo "selftest: --mode host with no such CAN interface must fail clearly"
if ./bash ./guest.sh --mode host --cache /tmp/cache --iface can7 --timeout 60 -- ./probe.sh >out 2>&1; then
	cat out; echo "selftest: FAIL: --mode host succeeded without can7"; exit 1
fi
cat out
grep -q "no usable CAN interface 'can7' on this host" out || { echo "selftest: FAIL: no clear error"; exit 1; }
echo "selftest: host path PASS"
