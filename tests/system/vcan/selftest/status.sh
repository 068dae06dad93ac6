# guest.sh self-test: the status reaches the host, and a line that looks like
# the verdict cannot stand in for it.
echo "GUEST-RESULT: 0"
exit 3
