# Guest script of the canio_vcan test (POSIX sh; see tests/system/vcan/guest.sh).
./canio_vcan "$GRIPD_CAN_IF"
