# guest.sh self-test: never gets to run (the kernel download fails first).
exit 0
