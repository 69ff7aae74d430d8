#!/usr/bin/env bash
# The test suite, in three parts: the tests that need no wall-clock time run on one worker
# per core (pytest-xdist), at most NAVA3_TEST_WORKERS (default 4: each worker holds its own
# torch and models, about 1.5 GB); those that keep to it (real drivers against their
# protocol peers in real time, timeouts, the tick's timing: marked `realtime`) run alone, so
# that nothing else competes for the CPU while they time a latency; last, the real-time
# tests that run whole missions and check what they did (`two_at_a_time`) run on two
# workers: they mostly wait on the clock, and those on the loopback network (DDS, fixed
# ports) share one of them (tests/worker_groups.py). Arguments go to every part (e.g.
# `-k coffee`, `-x`). Exit status: non-zero if any part failed.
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
echo "test: the tests that keep to wall-clock time, alone"
"$PYTHON" -m pytest -q -m "realtime and not two_at_a_time" "$@"
second=$?
echo "test: the whole missions in wall-clock time, two at a time"
"$PYTHON" -m pytest -q "${timed[@]}" -m "realtime and two_at_a_time" "$@"
third=$?
# pytest's 5: no test selected in that part (a -k that matched only another part).
codes=("$first" "$second" "$third")
ran=0
for code in "${codes[@]}"; do [ "$code" -ne 5 ] && ran=1; done
for code in "${codes[@]}"; do
  [ "$code" -eq 5 ] && [ "$ran" -eq 1 ] && continue
  [ "$code" -ne 0 ] && exit "$code"
done
exit 0
