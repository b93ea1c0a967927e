#!/usr/bin/env bash
# The vantage command line: exit codes (0 ok, 2 bad usage/config) and the messages a user sees.
set -u
bin=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
expect() {  # expected-rc, expected-stderr-substring, args...
  local rc=$1 want=$2
  shift 2
  local out
  out=$("$bin" "$@" 2>&1 >/dev/null)
  local got=$?
  if [ "$got" -ne "$rc" ]; then
    echo "FAIL: vantage $* exited $got, expected $rc"; echo "$out"; fail=1; return
  fi
  if [ -n "$want" ] && ! grep -qF -- "$want" <<<"$out"; then
    echo "FAIL: vantage $*: stderr lacks: $want"; echo "got: $out"; fail=1; return
  fi
  echo "ok: vantage $* -> $got"
}
mkdir -p "$tmp/config/missions" "$tmp/config/robots"
cp "$src/config/robots/spot.yaml" "$tmp/config/robots/"
printf 'mission:\n  name: t\nrobot: spot\nscheduler:\n  tick_hz: 1000\n  stall_timeot_s: 5\n' \
  >"$tmp/config/missions/typo.yaml"
printf 'mission:\n  name: t\n  max_mission_time_s: -4\nrobot: spot\n' >"$tmp/config/missions/range.yaml"
printf 'mission:\n  name: t\nrobot: spot\n' >"$tmp/config/missions/good.yaml"

expect 0 "" --version
expect 0 "" --help
expect 2 "--config FILE is required"
expect 2 "" --no-such-flag
expect 2 "typo.yaml:6: unknown key 'stall_timeot_s' in 'scheduler' (did you mean 'stall_timeout_s'?)" \
  --config "$tmp/config/missions/typo.yaml"
expect 2 "range.yaml:3: max_mission_time_s = -4 is out of range: allowed 1 to 86400 s" \
  --config "$tmp/config/missions/range.yaml"
expect 2 "--set robot.height_m=7: height_m = 7 is out of range: allowed 0.1 to 3 m" \
  --config "$tmp/config/missions/good.yaml" --set robot.height_m=7
expect 2 "cannot open the file" --config "$tmp/nope.yaml"
expect 2 "" --config "$tmp/config/missions/good.yaml" --clock sometimes
expect 0 "" --config "$tmp/config/missions/good.yaml" --print-config
# Every shipped mission loads and validates as it is.
for m in "$src"/config/missions/*.yaml; do
  expect 0 "" --config "$m" --print-config
done
exit $fail
