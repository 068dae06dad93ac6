# guest.sh self-test: a script that never ends must fail the test at --timeout.
echo "selftest: hanging on purpose"
sleep 100000
