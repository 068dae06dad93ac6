# Guest script of the vcan_probe test (POSIX sh; runs in the QEMU guest or on
# a host with vcan, see guest.sh): the probe on the interface guest.sh set up.
# VCAN_PROBE_EMULATED=1 labels the figures as emulated on the host path too.
set -e
emulated=
if [ "$GRIPD_GUEST_MODE" = guest ] || [ -n "${VCAN_PROBE_EMULATED:-}" ]; then emulated=-e; fi
./vcan_probe -i "$GRIPD_CAN_IF" -n "${VCAN_PROBE_FRAMES:-500}" $emulated
