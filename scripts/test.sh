#!/usr/bin/env bash
# The test suite, in two parts: the tests that keep to wall-clock time (real drivers against
# their protocol peers in real time, timeouts, the tick's timing: marked `realtime`) run
# after the rest, on at most two workers: they mostly wait on the clock (two of them load
# two cores about half), and those on the loopback network (DDS, fixed ports) share one
# worker (tests/worker_groups.py). The rest run on one worker per core (pytest-xdist), at
# most NAVA3_TEST_WORKERS (default 4: each worker holds its own torch and models, about
# 1.5 GB). Arguments go to both parts (e.g. `-k coffee`, `-x`). Exit status: non-zero if
# either part failed.
set -uo pipefail
cd "$(dirname "$0")/.."
PYTHON=.venv/bin/python
[ -x "$PYTHON" ] || { echo "test: no .venv; run bash scripts/setup.sh first" >&2; exit 2; }
limit=${NAVA3_TEST_WORKERS:-4}
[[ "$limit" =~ ^[0-9]+$ ]] || { echo "test: NAVA3_TEST_WORKERS must be a whole number, not '$limit'" >&2; exit 2; }
cores=$(nproc 2>/dev/null || echo 1)
workers=$(( cores < limit ? cores : limit ))
# loadgroup: tests in one xdist_group share a worker (the wheel's builds share build/).
parallel=(-n "$workers" --dist loadgroup)
[ "$workers" -le 1 ] && parallel=(-n 0)
timed=(-n 2 --dist loadgroup)
[ "$workers" -le 1 ] && timed=(-n 0)

echo "test: the tests that need no wall-clock time, on $workers worker(s)"
"$PYTHON" -m pytest -q "${parallel[@]}" -m "not realtime" "$@"
first=$?
echo "test: the tests that keep to wall-clock time, on ${timed[1]/0/1} worker(s)"
"$PYTHON" -m pytest -q "${timed[@]}" -m realtime "$@"
second=$?
# pytest's 5: no test selected in that part (a -k that matched only the other part).
[ "$first" -eq 5 ] && [ "$second" -ne 5 ] && first=0
[ "$second" -eq 5 ] && [ "$first" -ne 5 ] && second=0
[ "$first" -ne 0 ] && exit "$first"
exit "$second"
