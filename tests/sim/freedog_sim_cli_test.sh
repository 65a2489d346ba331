#!/bin/sh
# freedog-sim's command-line contract: a short walk writes a dataset; a non-empty folder is
# refused without --force and replaced with it; bad options fail with a message naming the
# problem and write nothing.
set -u
SIM="$1"
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$SIM" --list >"$WORK/list.txt" || fail "--list exited non-zero"
grep -q walk_straight "$WORK/list.txt" || fail "--list does not name walk_straight"
grep -q friction "$WORK/list.txt" || fail "--list does not show the friction key"

"$SIM" walk_straight --out "$WORK/a" --set steps=2 --quiet >/dev/null || fail "short walk failed"
for f in dataset.yaml calibration.yaml joints.csv imu.csv feet.csv mocap.csv truth/body.csv truth/contacts.csv; do
  [ -f "$WORK/a/$f" ] || fail "missing $f"
done

# Refuses the non-empty folder and leaves it untouched.
cp "$WORK/a/joints.csv" "$WORK/joints_before.csv"
if "$SIM" walk_straight --out "$WORK/a" --set steps=2 --seed 5 --quiet 2>"$WORK/err.txt"; then
  fail "overwrote a non-empty folder without --force"
fi
grep -q -- "--force" "$WORK/err.txt" || fail "refusal does not mention --force"
cmp -s "$WORK/a/joints.csv" "$WORK/joints_before.csv" || fail "refused run changed the folder"
"$SIM" walk_straight --out "$WORK/a" --set steps=2 --seed 5 --force --quiet >/dev/null || fail "--force failed"
grep -q "seed: 5" "$WORK/a/dataset.yaml" || fail "--force did not replace the dataset"

# A short trot with a small camera: frames in arrival order, no temporary folder left.
"$SIM" trot_straight --out "$WORK/cam" --set trot.cycles=2 --camera firewire --set camera.width=64 \
  --set camera.height=48 --set camera.stale_rate=5 --quiet >/dev/null || fail "trot with camera failed"
head -1 "$WORK/cam/cam0/frames.csv" | grep -q "^t_ns,file,t_arrival_ns" || fail "frames.csv lacks t_arrival_ns"
[ -f "$WORK/cam/truth/calibration.yaml" ] || fail "missing truth/calibration.yaml"
ls -a "$WORK" | grep -q "frames" && fail "temporary frame folder left behind"
"$SIM" --list chessboard_intrinsics >"$WORK/list2.txt" || fail "--list of a scenario failed"
grep -q chessboard_intrinsics "$WORK/list2.txt" || fail "--list does not name chessboard_intrinsics"

# Bad options: clear message, nothing written.
check_bad() {
  expected="$1"; shift
  if "$SIM" "$@" --out "$WORK/bad" --quiet 2>"$WORK/err.txt"; then fail "accepted: $*"; fi
  grep -q "$expected" "$WORK/err.txt" || fail "message for '$*' lacks '$expected': $(cat "$WORK/err.txt")"
  [ ! -e "$WORK/bad" ] || fail "bad options '$*' wrote $WORK/bad"
}
check_bad "unknown scenario" moonwalk
check_bad "no_such_key" walk_straight --set no_such_key=1
check_bad "friction" walk_straight --set friction=abc
check_bad "friction" walk_straight --set friction=-1
check_bad "key=value" walk_straight --set friction
check_bad "camera" walk_straight --camera kinect
echo "freedog-sim CLI: all checks passed"
