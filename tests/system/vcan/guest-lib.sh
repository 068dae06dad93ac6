# Shared by guest.sh and systemd-guest.sh (sourced, bash): argument parsing,
# the cached Debian kernel, the host vcan fast path and the QEMU run with its
# console verdict.
#
# Cache layout (under --cache DIR):
#   kernel/<kernel package>_<package version>/   vmlinuz, release, can.ko,
#       can-raw.ko, can-dev.ko, vcan.ko, modules/ (the kernel package's own
#       lib/modules/<release>/ tree with only those four modules), .ready
#   kernel/resolved    the kernel package and version apt named last, keyed
#                      by the apt lists (apt-cache is slow where its cache is off)
#   kernel.lock        flock held while a kernel is being downloaded
#   systemd/<suite>-<recipe hash>/base.cpio   systemd-guest.sh's root fs, packed
#   systemd.lock       flock held while it is being built
#   runs/run.XXXXXX/   one run's initramfs, removed when the run ends (or by
#                      the next run, when a killed run left it behind)
# A kernel folder is filled in a scratch folder and renamed into place, so a
# reader either sees it complete (with .ready) or not at all.

GL_PROG=${GL_PROG:-$(basename "$0")}
GL_CAN_MODULES=(can can-raw can-dev vcan)   # load order: vcan needs can-dev
GL_CAN_MODULE_PATHS=(net/can/can net/can/can-raw drivers/net/can/dev/can-dev drivers/net/can/vcan)

gl_die() { echo "$GL_PROG: error: $*" >&2; exit 2; }
gl_note() { echo "$GL_PROG: $*" >&2; }

gl_usage() {
	cat <<EOF
Usage: $GL_PROG [options] -- GUEST_SCRIPT [ARG...]
Runs GUEST_SCRIPT (POSIX sh) where SocketCAN is real and exits with its status.
  --cache DIR        cache folder (kernel, root file systems); default
                     \$GRIPD_GUEST_CACHE or ./guest-cache
  --timeout S        fail after S seconds of wall time (default 300)
  --file SRC[:DEST]  copy SRC into the run folder as DEST (relative; default
                     its base name); repeatable. Binaries must be static.
  --env NAME=VALUE   set NAME for the guest script; repeatable
  --mode MODE        auto (default, or \$GRIPD_VCAN_MODE): the host when it has
                     vcan, else a QEMU guest; host: host only; guest: QEMU only
  --iface NAME       host path: the CAN interface to use (default vcan0)
  --mem MB           guest memory (default $GL_MEM)
  --keep             keep the run folder (printed) for a look afterwards
\$GRIPD_GUEST_QEMU_ARGS: more QEMU options for the guest (split at blanks), e.g.
"-icount shift=0,sleep=off" (a guest clock that counts instructions).
The script runs in the run folder, with GRIPD_GUEST_MODE (host|guest),
GRIPD_GUEST_DIR (the run folder) and GRIPD_CAN_IF (the interface, up) set.
The last line printed is "GUEST-RESULT: <status>".
EOF
}

# gl_parse_args "$@": fills GL_CACHE GL_TIMEOUT GL_FILES GL_ENVS GL_MODE
# GL_IFACE GL_MEM GL_KEEP GL_SCRIPT GL_ARGS.
gl_parse_args() {
	GL_CACHE=${GRIPD_GUEST_CACHE:-./guest-cache}
	GL_TIMEOUT=300
	GL_FILES=()
	GL_ENVS=()
	GL_MODE=${GRIPD_VCAN_MODE:-auto}
	GL_IFACE=vcan0
	GL_KEEP=0
	GL_SCRIPT=
	GL_ARGS=()
	while [ $# -gt 0 ]; do
		case $1 in
		--cache) GL_CACHE=${2:?--cache needs a folder}; shift 2 ;;
		--timeout) GL_TIMEOUT=${2:?--timeout needs seconds}; shift 2 ;;
		--file) GL_FILES+=("${2:?--file needs SRC[:DEST]}"); shift 2 ;;
		--env) GL_ENVS+=("${2:?--env needs NAME=VALUE}"); shift 2 ;;
		--mode) GL_MODE=${2:?--mode needs auto, host or guest}; shift 2 ;;
		--iface) GL_IFACE=${2:?--iface needs a name}; shift 2 ;;
		--mem) GL_MEM=${2:?--mem needs megabytes}; shift 2 ;;
		--keep) GL_KEEP=1; shift ;;
		-h|--help) gl_usage; exit 0 ;;
		--) shift; break ;;
		*) gl_usage >&2; gl_die "unknown option '$1'" ;;
		esac
	done
	[ $# -ge 1 ] || { gl_usage >&2; gl_die "no guest script given (after --)"; }
	GL_SCRIPT=$1; shift
	GL_ARGS=("$@")
	[ -f "$GL_SCRIPT" ] || gl_die "guest script '$GL_SCRIPT' not found"
	[[ $GL_TIMEOUT =~ ^[0-9]+$ ]] && [ "$GL_TIMEOUT" -gt 0 ] || gl_die "--timeout '$GL_TIMEOUT' is not a positive number of seconds"
	[[ $GL_MEM =~ ^[0-9]+$ ]] || gl_die "--mem '$GL_MEM' is not a number of megabytes"
	case $GL_MODE in auto|host|guest) ;; *) gl_die "--mode '$GL_MODE' is not auto, host or guest" ;; esac
	[[ $GL_IFACE =~ ^[A-Za-z0-9_.-]{1,15}$ ]] || gl_die "--iface '$GL_IFACE' is not an interface name"
	local f src dest e
	for f in "${GL_FILES[@]}"; do
		src=${f%%:*}; dest=${f#*:}; [ "$dest" != "$f" ] || dest=$(basename "$src")
		[ -e "$src" ] || gl_die "--file '$f': '$src' not found"
		case $dest in /*|*..*|'') gl_die "--file '$f': DEST must be a relative path inside the run folder" ;; esac
	done
	for e in "${GL_ENVS[@]}"; do
		[[ $e =~ ^[A-Za-z_][A-Za-z0-9_]*= ]] || gl_die "--env '$e' is not NAME=VALUE"
	done
	mkdir -p "$GL_CACHE" || gl_die "cannot create the cache folder '$GL_CACHE'"
	GL_CACHE=$(cd "$GL_CACHE" && pwd)
}

# gl_squote WORD: WORD quoted for POSIX sh.
gl_squote() { printf "'%s'" "${1//\'/\'\\\'\'}"; }

# gl_copy_files DIR: the --file list copied into DIR.
gl_copy_files() {
	local dir=$1 f src dest
	for f in "${GL_FILES[@]}"; do
		src=${f%%:*}; dest=${f#*:}; [ "$dest" != "$f" ] || dest=$(basename "$src")
		mkdir -p "$dir/$(dirname "$dest")"
		cp -R "$src" "$dir/$dest" || gl_die "cannot copy '$src' into the run folder"
		if [ -f "$src" ] && command -v readelf >/dev/null && readelf -l "$src" 2>/dev/null | grep -q 'INTERP'; then
			gl_note "warning: '$src' is dynamically linked; the guest has no shared libraries (build it with -static)"
		fi
	done
}

# gl_runner FILE MODE DIR IFACE: the sh script that runs the guest script with
# its environment and arguments (same on both paths).
gl_runner() {
	local out=$1 mode=$2 dir=$3 iface=$4 e a
	{
		echo "export GRIPD_GUEST_MODE=$mode GRIPD_GUEST_DIR=$(gl_squote "$dir") GRIPD_CAN_IF=$iface"
		for e in "${GL_ENVS[@]}"; do echo "export ${e%%=*}=$(gl_squote "${e#*=}")"; done
		echo "cd \"\$GRIPD_GUEST_DIR\" || exit 125"
		printf 'exec sh ./.guest-script'
		for a in "${GL_ARGS[@]}"; do printf ' %s' "$(gl_squote "$a")"; done
		echo
	} >"$out"
}

# --- the host fast path ------------------------------------------------------

# gl_host_iface_ready IFACE: IFACE exists, is a CAN interface and is up.
gl_host_iface_ready() {
	local sys=/sys/class/net/$1
	[ -d "$sys" ] || return 1
	[ "$(cat "$sys/type" 2>/dev/null)" = 280 ] || return 1   # ARPHRD_CAN
	(( $(cat "$sys/flags") & 1 ))                           # IFF_UP
}

# gl_host_prepare IFACE: make IFACE usable on the host if we can; sets
# GL_HOST_CREATED=1 when we created it (to delete it afterwards).
gl_host_prepare() {
	local i=$1
	GL_HOST_CREATED=0
	gl_host_iface_ready "$i" && return 0
	command -v ip >/dev/null || return 1
	if [ -d "/sys/class/net/$i" ]; then
		ip link set dev "$i" up 2>/dev/null || return 1
	else
		case $i in vcan*) ;; *) return 1 ;; esac
		modprobe vcan 2>/dev/null || true
		ip link add dev "$i" type vcan 2>/dev/null || return 1
		GL_HOST_CREATED=1
		ip link set dev "$i" up 2>/dev/null || { ip link del dev "$i" 2>/dev/null; GL_HOST_CREATED=0; return 1; }
	fi
	gl_host_iface_ready "$i"
}

# gl_run_host: the guest script on the host's interface (ready, lock held);
# exits with its status.
gl_run_host() {
	local dir rc t0
	dir=$(mktemp -d "${TMPDIR:-/tmp}/gripd-host-run.XXXXXX") || gl_die "mktemp failed"
	# shellcheck disable=SC2064
	trap "gl_host_cleanup '$dir'" EXIT
	gl_copy_files "$dir"
	cp "$GL_SCRIPT" "$dir/.guest-script"
	gl_runner "$dir/.runner" host "$dir" "$GL_IFACE"
	gl_note "host path on $GL_IFACE (the host has SocketCAN); run folder $dir"
	t0=$(gl_now)
	set +e
	timeout -k 5 "$GL_TIMEOUT" sh "$dir/.runner" </dev/null
	rc=$?
	set -e
	[ $rc -ne 124 ] || gl_note "error: the script timed out after $GL_TIMEOUT s"
	echo "GUEST-RESULT: $rc"
	gl_note "host path, status $rc, $(gl_since "$t0") s wall"
	exit $rc
}

gl_host_cleanup() {
	if [ "$GL_KEEP" = 1 ]; then gl_note "kept the run folder $1"; else rm -rf "$1"; fi
	if [ "${GL_HOST_CREATED:-0}" = 1 ]; then ip link del dev "$GL_IFACE" 2>/dev/null || true; fi
}

# Wall-clock seconds: gl_now, and gl_since T0 to print the time elapsed.
gl_now() { echo "${EPOCHREALTIME/,/.}"; }
gl_since() { echo "$(gl_now) $1" | awk '{ printf "%.1f", $1 - $2 }'; }

# gl_try_host: in auto or host mode, run on the host if it has the interface
# (does not return then). In host mode without it, fail. Runs on one host
# interface are serialised (a bench must not hear another bench's frames).
gl_try_host() {
	local lock=${TMPDIR:-/tmp}/gripd-can-$GL_IFACE.lock
	[ "$GL_MODE" != guest ] || return 0
	command -v flock >/dev/null || gl_die "flock not found (Debian package util-linux)"
	exec 8>>"$lock" || gl_die "cannot open the lock '$lock'"
	flock 8 || gl_die "flock $lock failed"
	if gl_host_prepare "$GL_IFACE"; then
		gl_run_host
	fi
	flock -u 8
	exec 8>&-
	[ "$GL_MODE" = auto ] || gl_die "--mode host: no usable CAN interface '$GL_IFACE' on this host (it must exist and be up, or be a vcan that 'ip link add dev $GL_IFACE type vcan' can create: needs the vcan module and root)"
	gl_note "the host has no usable $GL_IFACE: running in a QEMU guest with Debian's kernel"
}

# --- the Debian kernel, cached -----------------------------------------------

# gl_kernel_resolve: GL_KPKG and GL_KVER, the kernel package that
# linux-image-amd64 depends on and its candidate version (or the overrides
# GRIPD_GUEST_KERNEL_PKG / GRIPD_GUEST_KERNEL_VERSION). apt-cache reads every
# list each time where its own cache is off (several seconds on a busy
# machine), so the answer is kept beside the kernels, keyed by the lists.
gl_kernel_resolve() {
	local memo=$GL_CACHE/kernel/resolved stamp line
	GL_KPKG=${GRIPD_GUEST_KERNEL_PKG:-}
	GL_KVER=${GRIPD_GUEST_KERNEL_VERSION:-}
	stamp=$(ls -l --time-style=+%s /var/lib/apt/lists/ 2>/dev/null | grep '_Packages' | cksum | cut -d' ' -f1) || true
	if [ -z "$GL_KPKG$GL_KVER" ] && [ -f "$memo" ] && read -r line <"$memo" && [ "${line%% *}" = "$stamp" ]; then
		read -r _ GL_KPKG GL_KVER <<<"$line"
		[ -n "$GL_KPKG" ] && [ -n "$GL_KVER" ] && return 0
	fi
	if [ -z "$GL_KPKG" ]; then
		GL_KPKG=$(apt-cache depends linux-image-amd64 2>/dev/null | awk '$1 == "Depends:" && $2 ~ /^linux-image-/ { print $2; exit }') || true
	fi
	if [ -n "$GL_KPKG" ] && [ -z "$GL_KVER" ]; then
		GL_KVER=$(apt-cache policy "$GL_KPKG" 2>/dev/null | awk '$1 == "Candidate:" && $2 != "(none)" { print $2; exit }') || true
	fi
	[ -n "$GL_KPKG" ] && [ -n "$GL_KVER" ] || return 1
	if [ -z "${GRIPD_GUEST_KERNEL_PKG:-}${GRIPD_GUEST_KERNEL_VERSION:-}" ]; then
		echo "$stamp $GL_KPKG $GL_KVER" >"$memo.$$" && mv "$memo.$$" "$memo" || true
	fi
}

# gl_kernel: GL_KDIR, a complete cached kernel folder; downloads it once.
gl_kernel() {
	local root=$GL_CACHE/kernel key newest
	mkdir -p "$root"
	if ! gl_kernel_resolve; then
		# No apt lists (or no apt): a kernel cached before still does.
		newest=$(ls -1dt "$root"/*/.ready 2>/dev/null | head -n 1) || true
		if [ -z "${GRIPD_GUEST_KERNEL_PKG:-}" ] && [ -n "$newest" ]; then
			GL_KDIR=$(dirname "$newest")
			gl_note "apt cannot name the kernel package of linux-image-amd64; using the cached $(basename "$GL_KDIR")"
			return 0
		fi
		gl_die "cannot find Debian's kernel package: 'apt-cache depends linux-image-amd64' / 'apt-cache policy ${GL_KPKG:-<package>}' name none (run apt-get update; package ${GL_KPKG:-unknown})"
	fi
	key=${GL_KPKG}_${GL_KVER}
	GL_KDIR=$root/$key
	[ -f "$GL_KDIR/.ready" ] && return 0
	command -v flock >/dev/null || gl_die "flock not found (Debian package util-linux)"
	exec 9>>"$GL_CACHE/kernel.lock" || gl_die "cannot open $GL_CACHE/kernel.lock"
	flock 9 || gl_die "flock $GL_CACHE/kernel.lock failed"
	if [ ! -f "$GL_KDIR/.ready" ]; then
		rm -rf "$root"/.fetch.*   # left by a killed download; none runs without the lock
		gl_kernel_fetch "$key"
	fi
	flock -u 9
	exec 9>&-
	[ -f "$GL_KDIR/.ready" ] || gl_die "the kernel folder $GL_KDIR is incomplete"
}

# gl_kernel_fetch KEY: download and unpack the kernel package into GL_KDIR
# (called with kernel.lock held).
gl_kernel_fetch() {
	local key=$1 tmp deb rel m i src t0
	t0=$(gl_now)
	tmp=$(mktemp -d "$GL_CACHE/kernel/.fetch.XXXXXX")
	gl_note "downloading $GL_KPKG ($GL_KVER) once into $GL_CACHE/kernel"
	if ! (cd "$tmp" && apt-get download -q "$GL_KPKG=$GL_KVER") >"$tmp/download.log" 2>&1 &&
		[ "$(id -u)" = 0 ] && [ -z "${GRIPD_GUEST_KERNEL_VERSION:-}${GRIPD_GUEST_NO_APT_UPDATE:-}" ]; then
		# The mirror keeps only the current kernel: stale apt lists name a gone one.
		gl_note "download failed; apt lists may be stale: apt-get update, then once more"
		if apt-get update -qq >>"$tmp/download.log" 2>&1 && gl_kernel_resolve; then
			key=${GL_KPKG}_${GL_KVER}
			GL_KDIR=$GL_CACHE/kernel/$key
			[ ! -f "$GL_KDIR/.ready" ] || { rm -rf "$tmp"; return 0; }
			(cd "$tmp" && apt-get download -q "$GL_KPKG=$GL_KVER") >>"$tmp/download.log" 2>&1 || true
		fi
	fi
	deb=$(ls "$tmp"/*.deb 2>/dev/null | head -n 1) || true
	if [ -z "$deb" ]; then
		sed 's/^/  apt: /' "$tmp/download.log" >&2
		rm -rf "$tmp"
		gl_die "could not download the kernel package $GL_KPKG ($GL_KVER) with apt-get download; the guest path needs it (network to the Debian mirror, and current apt lists: apt-get update)"
	fi
	mkdir "$tmp/x"
	# Only what the guests use, not the whole package (dpkg -x would unpack
	# ~400 MB); the modules may be compressed (.ko.xz, .ko.zst).
	local pat=('./boot/vmlinuz-*' './lib/modules/*/modules.*')
	for m in "${GL_CAN_MODULE_PATHS[@]}"; do pat+=("./lib/modules/*/kernel/$m.ko*"); done
	dpkg-deb --fsys-tarfile "$deb" | tar -x -C "$tmp/x" --wildcards "${pat[@]}" 2>"$tmp/tar.log" ||
		{ cat "$tmp/tar.log" >&2; rm -rf "$tmp"; gl_die "could not unpack $(basename "$deb") (dpkg-deb | tar)"; }
	rel=$(ls "$tmp/x/lib/modules" 2>/dev/null | head -n 1) || true
	[ -n "$rel" ] && ls "$tmp/x/boot/vmlinuz-$rel" >/dev/null 2>&1 || {
		cat "$tmp/tar.log" >&2; rm -rf "$tmp"; gl_die "$deb has no boot/vmlinuz-* or lib/modules/*"; }
	mkdir "$tmp/k"
	mv "$tmp/x/boot/vmlinuz-$rel" "$tmp/k/vmlinuz"
	echo "$rel" >"$tmp/k/release"
	echo "$GL_KPKG $GL_KVER" >"$tmp/k/package"
	mv "$tmp/x/lib/modules/$rel" "$tmp/k/modules"
	for i in "${!GL_CAN_MODULES[@]}"; do
		m=${GL_CAN_MODULES[$i]}
		src=$tmp/k/modules/kernel/${GL_CAN_MODULE_PATHS[$i]}
		# busybox insmod reads plain .ko only: decompress here on the host
		local z tool
		for z in xz:xz zst:zstd gz:gzip; do
			tool=${z#*:}
			[ -f "$src.ko.${z%%:*}" ] || continue
			command -v "$tool" >/dev/null || { rm -rf "$tmp"; gl_die "the modules are .ko.${z%%:*}: $tool is needed (Debian package ${tool/xz/xz-utils})"; }
			"$tool" -dc "$src.ko.${z%%:*}" >"$src.ko" && rm "$src.ko.${z%%:*}"
		done
		[ -f "$src.ko" ] || { rm -rf "$tmp"; gl_die "the kernel package $GL_KPKG has no ${GL_CAN_MODULE_PATHS[$i]}.ko (is CAN built as modules in it?)"; }
		ln -s "modules/kernel/${GL_CAN_MODULE_PATHS[$i]}.ko" "$tmp/k/$m.ko"
	done
	# Module file names as the modules.order lists them, for depmod in a root fs.
	sed -i 's/\.ko\.\(xz\|zst\|gz\)$/.ko/' "$tmp/k/modules/modules.order"
	touch "$tmp/k/.ready"
	rm -rf "$GL_KDIR"   # an incomplete one (no .ready): no reader uses it
	mv "$tmp/k" "$GL_KDIR"
	rm -rf "$tmp"
	gl_note "kernel $rel ($GL_KPKG $GL_KVER) cached in $GL_KDIR, $(gl_since "$t0") s"
}

# --- the QEMU run ------------------------------------------------------------

# gl_new_run: GL_RUN, a fresh run folder under the cache, removed at exit.
# Each run holds a lock on its folder while it lives (QEMU inherits it), so
# folders left by a killed run (a ctest timeout) are found and removed here.
gl_new_run() {
	local d
	mkdir -p "$GL_CACHE/runs"
	for d in "$GL_CACHE"/runs/run.*; do
		[ -d "$d" ] && [ -n "$(find "$d" -maxdepth 0 -mmin +1)" ] || continue   # not one being made now
		if exec 6<"$d/.lock" 2>/dev/null; then
			if flock -n 6; then rm -rf "$d"; fi
			exec 6<&-
		fi
	done
	GL_RUN=$(mktemp -d "$GL_CACHE/runs/run.XXXXXX") || gl_die "cannot make a run folder in $GL_CACHE/runs"
	exec 6>"$GL_RUN/.lock"
	flock -n 6 || gl_die "cannot lock $GL_RUN/.lock"
	# shellcheck disable=SC2064
	trap "gl_run_cleanup" EXIT
}

gl_run_cleanup() {
	if [ "$GL_KEEP" = 1 ]; then gl_note "kept the run folder $GL_RUN"; else rm -rf "$GL_RUN"; fi
}

# gl_token: a random word the init prints in its verdict, so that no line the
# guest script prints can pass for the verdict.
gl_token() { od -An -N8 -tx1 /dev/urandom | tr -d ' \n'; }

# gl_qemu INITRAMFS APPEND TOKEN [QEMU ARGS...]: boots GL_KDIR's kernel with
# INITRAMFS, shows the console, and exits with the status in the verdict line
# "GUEST-RESULT: <n> <TOKEN>" (the init prints it; we reprint it without the token).
gl_qemu() {
	local initrd=$1 append=$2 token=$3 log=$GL_RUN/console.log rc verdict t0
	shift 3
	command -v qemu-system-x86_64 >/dev/null || gl_die "qemu-system-x86_64 not found (Debian package qemu-system-x86)"
	t0=$(gl_now)
	set +e
	timeout -k 10 "$GL_TIMEOUT" qemu-system-x86_64 -accel tcg -nographic -no-reboot \
		-nic none -m "$GL_MEM" -kernel "$GL_KDIR/vmlinuz" -initrd "$initrd" -append "$append" "$@" </dev/null 2>&1 |
		sed -u 's/\r$//; s/\x1bc//g; s/\x1b\[[0-9;?]*[A-Za-z]//g' | tee "$log" | grep -v "GUEST-RESULT: [0-9]* $token"
	rc=${PIPESTATUS[0]}
	set -e
	verdict=$(sed -n "s/.*GUEST-RESULT: \([0-9][0-9]*\) $token.*/\1/p" "$log" | tail -n 1)
	if [ -n "$verdict" ]; then
		echo "GUEST-RESULT: $verdict"
		gl_note "guest path, kernel $(cat "$GL_KDIR/release") ($(cat "$GL_KDIR/package")), status $verdict, $(gl_since "$t0") s wall"
		exit "$verdict"
	fi
	if [ "$rc" = 124 ] || [ "$rc" = 137 ]; then
		gl_note "error: the guest gave no verdict within $GL_TIMEOUT s (hung, or too slow): killed"
	else
		gl_note "error: QEMU ended (status $rc) without a verdict from the guest (kernel panic, or the init failed: see the console above)"
	fi
	echo "GUEST-RESULT: 125"
	exit 125
}
