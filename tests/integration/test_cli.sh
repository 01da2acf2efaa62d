#!/usr/bin/env bash
# The command line people expect (issue 16): every program answers -h/--help (usage on stdout,
# exit 0) and --version (one line: cfsim version, git revision, IDL type hash); bad values are
# refused by name with exit 2 before anything starts, in well under a second (bounded here at 3 s,
# and at 15 s on a loaded machine, see refuse; a launcher that starts processes and waits for a
# timeout takes 20 s); a completed run ends with one summary line, and progress on a non-terminal is
# plain lines, one per tenth.
. "$(dirname "$0")/lib.sh"

# ---- -h, --help, --version of every program -------------------------------------------------
help_version_case() {
  local n=0 version_tail="" p name out
  for p in "$BIN"/cfsim-*; do
    [ -x "$p" ] || continue
    name="$(basename "$p")"
    for opt in -h --help; do
      out="$("$p" "$opt" 2>"$WORK/err")" || fail "$name $opt: exit $?"
      [[ "$out" == usage:* ]] || fail "$name $opt: stdout does not start with 'usage:': $out"
      [ ! -s "$WORK/err" ] || fail "$name $opt wrote on stderr: $(cat "$WORK/err")"
      # run from the build tree, not through ./cfsim: the usage names the program itself
      [[ "$out" != *"./cfsim"* ]] || fail "$name $opt: usage names ./cfsim: $out"
    done
    out="$("$p" --version)" || fail "$name --version: exit $?"
    [[ "$out" =~ ^$name\ \(cfsim\ [0-9.]+,\ git\ [0-9a-z-]+,\ IDL\ type\ hash\ [0-9a-f]{16}\)$ ]] ||
      fail "$name --version: '$out'"
    # every program carries the same build identity
    [ -z "$version_tail" ] || [ "${out#* }" = "$version_tail" ] ||
      fail "$name --version '$out' differs from the others ('$version_tail')"
    version_tail="${out#* }"
    n=$((n + 1))
  done
  [ "$n" -ge 20 ] || fail "only $n programs in $BIN"
  # through ./cfsim the usage names the ./cfsim command
  out="$(CFSIM_COMMAND="./cfsim run" "$BIN/cfsim-launch" --help)"
  [[ "$out" == "usage: ./cfsim run NAME|FILE"* ]] || fail "usage via ./cfsim: $out"
  out="$("$SRC/cfsim" help)"
  [[ "$out" == *"./cfsim params [PREFIX]"* ]] || fail "./cfsim help lists no params command"
  for c in test build fuzz; do
    out="$("$SRC/cfsim" "$c" --help)" || fail "./cfsim $c --help: exit $?"
    [[ "$out" == "usage: ./cfsim $c"* ]] || fail "./cfsim $c --help: $out"
  done
  echo "$n programs: -h, --help and --version; $version_tail"
}

# ---- refusals -------------------------------------------------------------------------------
# refuse TEXT ARGS...: cfsim-launch ARGS exits 2, naming TEXT on stderr in one line, creates no
# run directory, and does so within 3 s. The wall clock also counts the time a loaded machine
# keeps the launcher waiting for a CPU (6.6 s for a plain refusal at load 19): a refusal over
# 3 s on a loaded machine is timed again, up to 3 times, and if it never comes within 3 s there
# it must still come within 15 s, which tells a refusal from a launcher that started processes
# and waited for the 20 s start timeout. On a machine that is not loaded, over 3 s fails.
refuse() {
  local want="$1" t0 ms rc attempt what
  shift
  what="$(printf '%.100s' "$*")" # the arguments, cut (one is 100000 characters long)
  for attempt in 1 2 3; do
    rc=0
    t0=$(now_ms)
    timeout 60 "$BIN/cfsim-launch" "$@" --isolate --out "$WORK/run" >"$WORK/out" 2>"$WORK/err" || rc=$?
    ms=$(($(now_ms) - t0))
    [ "$rc" -eq 2 ] || fail_show "cfsim-launch $* (${#1} chars): exit $rc, expected 2: $(head -c 300 "$WORK/err")"
    grep -qF -- "$want" "$WORK/err" || fail "cfsim-launch ${*:0:3}: stderr lacks '$want': $(head -c 300 "$WORK/err")"
    [ ! -e "$WORK/run" ] || fail "cfsim-launch $*: created the run directory of a refused run"
    [ "$(wc -l <"$WORK/err")" -eq 1 ] || fail "cfsim-launch $*: more than one line: $(cat "$WORK/err")"
    [ "$ms" -gt 3000 ] || return 0
    [ "$ms" -le 15000 ] || fail "cfsim-launch $what: refused after $ms ms (at most 15 s even on a loaded machine)"
    machine_loaded || fail "cfsim-launch $what: refused after $ms ms (bound 3 s; load average $(cut -d' ' -f1 /proc/loadavg) on $(nproc) cores)"
    echo "note: cfsim-launch $what: refused after $ms ms on a loaded machine (load average $(cut -d' ' -f1 /proc/loadavg)); timed again"
  done
  echo "note: cfsim-launch $what: over 3 s in 3 attempts on a loaded machine, each within 15 s"
}

refusals_case() {
  refuse "cfsim run: --set: physics.mass = 0: must be >= 0.001 (vehicle mass, kg)" \
    paper/line --set physics.mass=0
  refuse "physics.mass = -0.03: must be >= 0.001" paper/line --set physics.mass=-0.03
  refuse "physics.mass = 1e-300: must be >= 0.001" paper/line --set physics.mass=1e-300
  refuse "fw_motor.cf21_mass = -0.033: must be >= 0.001" firmware/hover --set fw_motor.cf21_mass=-0.033
  refuse "physics.pwm_factor = 0: must be >= 0.1" paper/line --set physics.pwm_factor=0
  refuse "run.start_z = -1: must be >= 0" paper/line --set run.start_z=-1
  refuse "cfsim run: --realtime: run.realtime = -1: must be >= 0" paper/line --realtime -1
  refuse "cfsim run: --window: run.window = 0: must be >= 1" paper/line --window 0
  refuse "--window: run.window = 1000000000: must be <= 4096" paper/line --window 1000000000
  refuse "at most run.window = 860 for 64 vehicle(s)" swarm/64 --window 4096
  refuse "trajectory.rows = 2147483647: must be <= 10000000" paper/line --set trajectory.rows=2147483647
  refuse "run.lease_s = 0: must be >= 0.05" paper/line --set run.lease_s=0
  refuse "run.lease_s = -1: must be >= 0.05" paper/line --set run.lease_s=-1
  refuse "run.stall_timeout_s = 0: must be >= 0.5" paper/line --set run.stall_timeout_s=0
  refuse "physics.gravity': 'inf' is not a finite number" paper/line --set physics.gravity=inf
  refuse "unknown parameter 'physics.mas' (did you mean 'physics.mass'?)" paper/line --set physics.mas=1
  printf 'name: dup\nclients: [trajectory]\nphysics:\n  mass: 0.03\n  mass: 0.05\n' >"$WORK/dup.yaml"
  refuse "$WORK/dup.yaml:5: duplicate key 'physics.mass' (first at $WORK/dup.yaml:4)" "$WORK/dup.yaml"
  # a 16 MB scenario name, in the file and as the argument
  { printf 'name: '; head -c 16777216 /dev/zero | tr '\0' n; printf '\n'; } >"$WORK/long.yaml"
  refuse "$WORK/long.yaml:1: name is 16777216 characters long; at most 63" "$WORK/long.yaml"
  refuse "name or path is 100000 characters long" "$(head -c 100000 /dev/zero | tr '\0' n)"
  # each program refuses by itself too
  local p rc
  for p in physics controller timemaster recorder trajectory; do
    rc=0
    timeout 60 "$BIN/cfsim-$p" --scenario paper/line --set physics.mass=0 >"$WORK/out" 2>"$WORK/err" || rc=$?
    [ "$rc" -eq 2 ] || fail "cfsim-$p with physics.mass=0: exit $rc, expected 2"
    expect_in "$WORK/err" "physics.mass = 0: must be >= 0.001 (vehicle mass, kg)"
  done
  echo "20 hostile values refused by the launcher, and by 5 programs on their own"
}

# ---- summary line and plain progress ---------------------------------------------------------
summary_case() {
  local mode
  for mode in distributed fused; do
    local extra=()
    [ "$mode" = fused ] && extra=(--fused)
    "$BIN/cfsim-launch" paper/line --isolate --out "$WORK/$mode" "${extra[@]}" \
      >"$WORK/$mode.out" 2>"$WORK/$mode.err" || fail_show "$mode run failed"
    [ "$(wc -l <"$WORK/$mode.out")" -eq 1 ] || fail "$mode: stdout is not one line: $(cat "$WORK/$mode.out")"
    grep -qE "^cfsim run: paper/line: 7\.09 s simulated in [0-9.]+ s \([0-9.]+x real time\), completed; run directory $WORK/$mode\$" \
      "$WORK/$mode.out" || fail "$mode: summary line: $(cat "$WORK/$mode.out")"
  done
  # the time-master's progress on a file: plain lines, the last at 100%, no bar or carriage return
  ! grep -q $'\r' "$WORK/distributed.err" || fail "progress with carriage returns on a file"
  ! grep -qF '[#' "$WORK/distributed.err" || fail "progress bar on a file"
  expect_in "$WORK/distributed.err" "cfsim-timemaster: 100%  7.09 / 7.09 s simulated"
  local lines
  lines=$(grep -cE '^cfsim-timemaster: +[0-9]+%  ' "$WORK/distributed.err")
  [ "$lines" -ge 1 ] && [ "$lines" -le 10 ] || fail "$lines progress lines, expected 1 to 10"
  # a slower (paced) run reports every tenth
  "$BIN/cfsim-launch" paper/line --isolate --out "$WORK/paced" --realtime 4 --set trajectory.rows=960 \
    >"$WORK/paced.out" 2>"$WORK/paced.err" || fail_show "paced run failed"
  lines=$(grep -cE '^cfsim-timemaster: +[0-9]+%  ' "$WORK/paced.err")
  [ "$lines" -eq 10 ] || fail "paced run: $lines progress lines, expected 10: $(cat "$WORK/paced.err")"
  echo "summary line (distributed and fused); progress: plain lines"
}

# the launcher's own failures (not the input's) exit 1, as the README says: a run directory that
# cannot be made
machine_failure_case() {
  local rc=0
  : >"$WORK/not-a-dir"
  timeout 20 "$BIN/cfsim-launch" paper/line --isolate --out "$WORK/not-a-dir/run" \
    >"$WORK/out" 2>"$WORK/err" || rc=$?
  [ "$rc" -eq 1 ] || fail_show "run directory under a file: exit $rc, expected 1: $(cat "$WORK/err")"
  grep -qF "cannot create run directory $WORK/not-a-dir/run" "$WORK/err" \
    || fail "no reason naming the run directory: $(cat "$WORK/err")"
  echo "a run directory that cannot be made: exit 1, named"
}

run_case help_version help_version_case
run_case refusals refusals_case
run_case summary summary_case
run_case machine_failure machine_failure_case
finish_cases
