#!/usr/bin/env bash
# Like guest.sh, but the QEMU guest boots systemd as PID 1 from a Debian root
# file system (debootstrap minbase with systemd, systemd-networkd, iproute2,
# udev, kmod), for deployment tests. vcan0 is brought up by systemd-networkd;
# a unit runs the guest script and prints the verdict on the console.
#
#   tests/system/vcan/systemd-guest.sh --cache DIR --timeout S --file SRC[:DEST] ... -- GUEST_SCRIPT [ARG...]
#
# Differences from guest.sh:
#  - a DEST that starts with / is placed at that path in the guest's root file
#    system before boot (units, .netdev/.network files, configuration), e.g.
#    --file build/systemd/gripd.service:/etc/systemd/system/gripd.service; a
#    relative DEST goes into the run folder as with guest.sh.
#  - --bare: no vcan0 .netdev/.network of the harness (the test brings its
#    own); the script still gets GRIPD_CAN_IF=vcan0 and runs once it is up.
#  - the first run builds the root file system (needs root and the Debian
#    mirror apt uses, about a minute) and caches it under DIR/systemd/.
#  - the host path (a host with vcan0) runs the script on the host as guest.sh
#    does, with the host's own systemd; but a run with files for the root
#    file system (absolute DEST) always boots the guest.
set -euo pipefail
GL_PROG=systemd-guest.sh
GL_MEM=1536
# shellcheck source=guest-lib.sh
. "$(dirname "${BASH_SOURCE[0]}")/guest-lib.sh"

# Bump when the recipe below changes: the cached root file system is rebuilt.
SG_RECIPE=2
SG_PACKAGES=systemd,systemd-sysv,iproute2,udev,kmod,dbus

# Our own options (--bare, --file with an absolute DEST) are taken out here;
# the rest goes to gl_parse_args as for guest.sh.
bare=0
abs_files=()
rel_args=()
while [ $# -gt 0 ]; do
	case $1 in
	--) rel_args+=("$@"); break ;;
	--bare) bare=1; shift ;;
	--file)
		if [[ ${2:-} == *:/* ]]; then abs_files+=("$2"); else rel_args+=("$1" "${2:-}"); fi
		shift; [ $# -eq 0 ] || shift ;;
	*) rel_args+=("$1"); shift ;;
	esac
done
gl_parse_args "${rel_args[@]}"
for f in "${abs_files[@]}"; do
	src=${f%%:*}; dest=${f#*:}
	[ -e "$src" ] || gl_die "--file '$f': '$src' not found"
	case $dest in *..*|/) gl_die "--file '$f': DEST must be a plain path" ;; esac
done
# Files for the root file system are never installed on the host.
if [ ${#abs_files[@]} -gt 0 ]; then
	[ "$GL_MODE" != host ] || gl_die "--mode host: files with an absolute DEST go into the guest's root file system only"
	GL_MODE=guest
fi
gl_try_host

# --- the root file system, built once ----------------------------------------

sg_suite() { . /etc/os-release && echo "${VERSION_CODENAME:?no VERSION_CODENAME in /etc/os-release}"; }

# The Debian mirror apt already uses for the suite (none is written here).
sg_mirror() {
	local suite=$1 m
	m=${GRIPD_DEBIAN_MIRROR:-$(apt-get indextargets --format '$(REPO_URI) $(RELEASE) $(COMPONENT) $(IDENTIFIER)' 2>/dev/null |
		awk -v s="$suite" '$2 == s && $3 == "main" && $4 == "Packages" { print $1; exit }')}
	[ -n "$m" ] || gl_die "cannot find the Debian mirror for $suite in apt's sources (apt-get update, or set GRIPD_DEBIAN_MIRROR)"
	echo "$m"
}

# sg_rootfs: SG_BASE, the packed root file system (base.cpio), built once.
# Uncompressed: under TCG the guest kernel takes ~3 s longer to inflate it.
sg_rootfs() {
	local suite key dir tmp t0 mirror
	suite=$(sg_suite)
	key=$suite-$(echo "$SG_RECIPE $SG_PACKAGES" | cksum | cut -d' ' -f1)
	dir=$GL_CACHE/systemd/$key
	SG_BASE=$dir/base.cpio
	[ -f "$dir/.ready" ] && return 0
	mkdir -p "$GL_CACHE/systemd"
	exec 7>>"$GL_CACHE/systemd.lock" || gl_die "cannot open $GL_CACHE/systemd.lock"
	flock 7 || gl_die "flock $GL_CACHE/systemd.lock failed"
	if [ ! -f "$dir/.ready" ]; then
		[ "$(id -u)" = 0 ] || gl_die "building the systemd root file system once needs root (debootstrap, chroot); none is cached in $GL_CACHE/systemd"
		command -v debootstrap >/dev/null || gl_die "debootstrap not found (Debian package debootstrap)"
		rm -rf "$GL_CACHE"/systemd/.build.*   # left by a killed build; none runs without the lock
		mirror=$(sg_mirror "$suite")
		t0=$(gl_now)
		tmp=$(mktemp -d "$GL_CACHE/systemd/.build.XXXXXX")
		gl_note "building the systemd root file system ($suite, minbase + $SG_PACKAGES) once into $dir"
		if ! debootstrap --variant=minbase --include="$SG_PACKAGES" "$suite" "$tmp/tree" "$mirror" >"$tmp/debootstrap.log" 2>&1; then
			tail -n 30 "$tmp/debootstrap.log" >&2
			rm -rf "$tmp"
			gl_die "debootstrap $suite from $mirror failed (log above)"
		fi
		sg_configure "$tmp/tree"
		(cd "$tmp/tree" && find . -print0 | cpio --null -o -H newc --quiet) >"$tmp/base.cpio" ||
			{ rm -rf "$tmp"; gl_die "packing the root file system failed"; }
		du -sm "$tmp/tree" | cut -f1 >"$tmp/tree-mb"
		rm -rf "$tmp/tree"
		touch "$tmp/.ready"
		chmod 755 "$tmp"
		rm -rf "$dir"
		mv "$tmp" "$dir"
		gl_note "root file system: $(cat "$dir/tree-mb") MB, packed $(du -sm "$SG_BASE" | cut -f1) MB, built in $(gl_since "$t0") s"
	fi
	flock -u 7
	exec 7>&-
}

# sg_configure TREE: trim the tree and set it up to boot as an initramfs.
sg_configure() {
	local t=$1
	rm -rf "$t"/usr/share/doc/* "$t"/usr/share/man/* "$t"/usr/share/info/* "$t"/usr/share/locale/* \
		"$t"/var/cache/apt/* "$t"/var/lib/apt/lists/* "$t"/usr/share/i18n/*
	echo gripd-guest >"$t/etc/hostname"
	# A set machine id: an empty one means "first boot", and systemd-firstboot would prompt.
	od -An -N16 -tx1 /dev/urandom | tr -d ' \n' >"$t/etc/machine-id"
	echo >>"$t/etc/machine-id"
	chroot "$t" systemctl enable systemd-networkd.service >/dev/null 2>&1 || gl_die "cannot enable systemd-networkd in the root file system"
	# No prompts or logins on the console; nothing a test guest has no use for
	# (debug file systems, modules the tree does not hold, apt timers).
	chroot "$t" systemctl mask systemd-firstboot.service serial-getty@ttyS0.service getty@tty1.service \
		getty-static.service apt-daily.timer apt-daily-upgrade.timer dev-hugepages.mount \
		sys-kernel-debug.mount sys-kernel-tracing.mount modprobe@dm_mod.service \
		modprobe@efi_pstore.service modprobe@drm.service modprobe@fuse.service >/dev/null 2>&1 || true
	chroot "$t" systemctl set-default multi-user.target >/dev/null 2>&1 || true
}

# --- one run -----------------------------------------------------------------

# sg_usr PATH: PATH with /bin, /sbin, /lib written under /usr (the tree is
# merged-/usr; an initramfs entry must not replace those symlinks).
sg_usr() {
	case $1 in /bin/*|/sbin/*|/lib/*|/lib64/*) echo "/usr$1" ;; *) echo "$1" ;; esac
}

command -v cpio >/dev/null || gl_die "cpio not found (Debian package cpio)"
gl_kernel
sg_rootfs
gl_new_run
token=$(gl_token)
rel=$(cat "$GL_KDIR/release")
ov=$GL_RUN/overlay
mkdir -p "$ov/gripd" "$ov/usr/lib/modules" "$ov/etc/systemd/system/sysinit.target.wants" \
	"$ov/etc/systemd/system/multi-user.target.wants" "$ov/etc/systemd/network" "$ov/etc/modules-load.d"
cp -R "$GL_KDIR/modules" "$ov/usr/lib/modules/$rel"
printf 'can\ncan_raw\nvcan\n' >"$ov/etc/modules-load.d/gripd-guest-can.conf"

# depmod for the four modules runs in the guest (the host need not have kmod).
cat >"$ov/etc/systemd/system/gripd-guest-depmod.service" <<EOF
[Unit]
Description=gripd guest: module index for the CAN modules
DefaultDependencies=no
Before=systemd-modules-load.service systemd-udevd.service sysinit.target
[Service]
Type=oneshot
ExecStart=/usr/sbin/depmod -a $rel
EOF
ln -s ../gripd-guest-depmod.service "$ov/etc/systemd/system/sysinit.target.wants/"

if [ $bare = 0 ]; then
	printf '[NetDev]\nName=vcan0\nKind=vcan\n' >"$ov/etc/systemd/network/80-gripd-guest-vcan0.netdev"
	printf '[Match]\nName=vcan0\n\n[Network]\nLinkLocalAddressing=no\nIPv6AcceptRA=no\n' \
		>"$ov/etc/systemd/network/80-gripd-guest-vcan0.network"
fi

gl_copy_files "$ov/gripd"
for f in "${abs_files[@]}"; do
	src=${f%%:*}; dest=$(sg_usr "${f#*:}")
	mkdir -p "$ov$(dirname "$dest")"
	cp -R "$src" "$ov$dest" || gl_die "cannot copy '$src' to $dest in the guest"
done
cp "$GL_SCRIPT" "$ov/gripd/.guest-script"
gl_runner "$ov/gripd/.runner" guest /gripd vcan0

cat >"$ov/gripd/.wrapper" <<EOF
#!/bin/sh
# Waits for vcan0 (systemd-networkd brings it up), runs the guest script,
# prints the verdict on the console and powers off.
verdict() {
	echo "GUEST-RESULT: \$1 $token"
	sleep 0.2
	systemctl poweroff -ff || echo o >/proc/sysrq-trigger
}
n=0
until [ -r /sys/class/net/vcan0/flags ] && [ \$(( \$(cat /sys/class/net/vcan0/flags) & 1 )) = 1 ]; do
	n=\$((n + 1))
	if [ \$n -gt 300 ]; then
		echo "guest: vcan0 not up after 30 s"
		networkctl --no-pager 2>&1; ip -d link 2>&1; journalctl -b --no-pager -n 60 2>&1
		verdict 126
		exit 0
	fi
	sleep 0.1
done
echo "guest: systemd \$(systemctl --version | head -n 1 | cut -d' ' -f2), kernel \$(uname -r), vcan0 up after \$(cut -d' ' -f1 /proc/uptime) s; running the guest script"
sh /gripd/.runner </dev/null
verdict \$?
EOF
chmod 755 "$ov/gripd/.wrapper"
cat >"$ov/etc/systemd/system/gripd-guest.service" <<EOF
[Unit]
Description=gripd guest: the test script
After=systemd-networkd.service systemd-modules-load.service
[Service]
Type=exec
ExecStart=/gripd/.wrapper
StandardInput=null
StandardOutput=tty
StandardError=inherit
TTYPath=/dev/console
TimeoutStartSec=infinity
EOF
ln -s ../gripd-guest.service "$ov/etc/systemd/system/multi-user.target.wants/"

(cd "$ov" && find . -print0 | cpio --null -o -H newc -R 0:0 --quiet) >"$GL_RUN/overlay.cpio" ||
	gl_die "cpio could not pack the run's files"
# The kernel unpacks concatenated archives in order, the run's files over the
# base; an uncompressed one must start 4-byte aligned (zeros are skipped).
pad=$(( (4 - $(stat -c %s "$SG_BASE") % 4) % 4 ))
{ cat "$SG_BASE"; head -c "$pad" /dev/zero; cat "$GL_RUN/overlay.cpio"; } >"$GL_RUN/initramfs"
rm -f "$GL_RUN/overlay.cpio"

gl_qemu "$GL_RUN/initramfs" \
	"console=ttyS0 panic=-1 rdinit=/sbin/init systemd.show_status=0 loglevel=3 quiet no_timer_check" "$token" \
	-smp "${GRIPD_GUEST_SMP:-1}"
