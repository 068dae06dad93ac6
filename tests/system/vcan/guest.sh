#!/usr/bin/env bash
# Runs a test script where SocketCAN is real: on the host when it has vcan0,
# else in a QEMU guest that boots Debian's own kernel from a busybox initramfs
# with vcan0 up, and reads the script's status from the console.
#
#   tests/system/vcan/guest.sh --cache DIR --timeout S --file SRC[:DEST] ... -- GUEST_SCRIPT [ARG...]
#
# See gl_usage in guest-lib.sh for every option; the facts behind the recipe
# are in shared/notes/socketcan-in-a-vm.md.
set -euo pipefail
GL_PROG=guest.sh
GL_MEM=512
# shellcheck source=guest-lib.sh
. "$(dirname "${BASH_SOURCE[0]}")/guest-lib.sh"

gl_parse_args "$@"
gl_try_host

command -v cpio >/dev/null || gl_die "cpio not found (Debian package cpio)"
busybox=$(command -v busybox || true)
[ -n "$busybox" ] || gl_die "busybox not found (Debian package busybox-static)"
if command -v readelf >/dev/null && readelf -l "$busybox" | grep -q INTERP; then
	gl_die "$busybox is dynamically linked: the initramfs needs busybox-static"
fi
gl_kernel
gl_new_run
token=$(gl_token)
root=$GL_RUN/root
mkdir -p "$root"/{bin,sbin,usr/bin,usr/sbin,dev,proc,sys,tmp,lib/modules/gripd,gripd}
cp "$busybox" "$root/bin/busybox"
for m in "${GL_CAN_MODULES[@]}"; do cp -L "$GL_KDIR/$m.ko" "$root/lib/modules/gripd/"; done
gl_copy_files "$root/gripd"
cp "$GL_SCRIPT" "$root/gripd/.guest-script"
gl_runner "$root/gripd/.runner" guest /gripd vcan0

# The kernel opens /dev/console before init runs; an initramfs packed by a
# normal user cannot hold that device node, so init reopens it from devtmpfs.
cat >"$root/init" <<EOF
#!/bin/busybox sh
/bin/busybox --install -s
export PATH=/bin:/sbin:/usr/bin:/usr/sbin
mount -t devtmpfs devtmpfs /dev
exec </dev/console >/dev/console 2>&1
mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t tmpfs tmpfs /tmp
verdict() {
	echo "GUEST-RESULT: \$1 $token"
	sleep 0.2   # let the UART drain before the power goes
	poweroff -f
	echo o >/proc/sysrq-trigger
}
for m in ${GL_CAN_MODULES[*]}; do
	insmod /lib/modules/gripd/\$m.ko || { echo "guest init: insmod \$m.ko failed"; verdict 126; }
done
ip link add dev vcan0 type vcan && ip link set dev vcan0 up ||
	{ echo "guest init: cannot bring up vcan0"; verdict 126; }
echo "guest init: kernel \$(uname -r), vcan0 up; running the guest script"
sh /gripd/.runner </dev/null
verdict \$?
EOF
chmod 755 "$root/init"
(cd "$root" && find . -print0 | cpio --null -o -H newc -R 0:0 --quiet) >"$GL_RUN/initramfs.cpio" ||
	gl_die "cpio could not pack the initramfs"

gl_qemu "$GL_RUN/initramfs.cpio" "console=ttyS0 panic=-1 quiet no_timer_check" "$token" ${GRIPD_GUEST_QEMU_ARGS:-}
