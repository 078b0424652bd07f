#!/usr/bin/env bash
# mission-edit -i FILE under output faults: whatever fails, FILE stays byte-for-byte unchanged (cmp
# against a copy) and no temporary file is left. A full file system and a read-only one are tmpfs
# mounts in a private mount namespace (unshare -m; skipped where that is not allowed); the file
# size limit (ulimit -f) needs no privilege.
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

make_mission() {  # make_mission FILE N: a mission of N way-points
  mission-edit -i "$1" new --lat-deg 47.3977 --lon-deg 8.5456 || exit 70
  for i in $(seq 1 "$2"); do mission-edit -i "$1" add --ne-m "$i" 0 --alt-m 10 || exit 70; done
}
# after CASE CMD WANT STATUS DIR: FILE unchanged, the wanted status, nothing left behind
after() {
  local case=$1 cmd=$2 want=$3 st=$4 dir=$5 ok=1 how
  local left
  left=$(find "$dir" -maxdepth 1 -name '.m.jsonl.*' | wc -l)
  if cmp -s "$dir/m.jsonl" before.jsonl; then how="unchanged"; else how="CHANGED"; fi
  [ "$st" = "$want" ] && [ "$how" = unchanged ] && [ "$left" = 0 ] && ok=0
  result "$case" "$cmd" "$want, file unchanged, no temporary left" "status $st, file $how, $left temporary, \"$(lines_of err)\"" $ok
}

make_mission m.jsonl 20
cp m.jsonl before.jsonl

# A refused edit (bad index) and a missing directory component.
mission-edit -i m.jsonl remove 99 2>err; after "in-place: refused edit" "mission-edit -i m.jsonl remove 99" 64 $? .
echo plain >afile
mission-edit -i afile/m.jsonl add --ne-m 1 1 --alt-m 5 2>err; st=$?
ok=1; [ $st = 66 ] && [ "$(cat afile)" = plain ] && ok=0
result "in-place: path under a regular file" "mission-edit -i afile/m.jsonl add ..." "66, nothing written" "status $st, \"$(lines_of err)\"" $ok

# stdout on a full disk for a read-only subcommand on the file.
mission-edit -i m.jsonl list >/dev/full 2>err; after "in-place: list > /dev/full" "mission-edit -i m.jsonl list > /dev/full" 74 $? .

st=$(python3 "$FAULTS/closed_pipe.py" mission-edit -i m.jsonl list 2>err)
after "in-place: list into a closed pipe" "mission-edit -i m.jsonl list | (closed)" 141 "$st" .
# An edit writes nothing on stdout: a full stdout does not stop it (the file is the new version).
cp m.jsonl edit.jsonl
mission-edit -i edit.jsonl add --ne-m 99 0 --alt-m 10 >/dev/full 2>err; st=$?
mission-edit add --ne-m 99 0 --alt-m 10 <before.jsonl >want.jsonl 2>/dev/null
ok=1; [ $st = 0 ] && cmp -s edit.jsonl want.jsonl && ok=0
result "in-place: edit with stdout on /dev/full" "mission-edit -i m.jsonl add ... > /dev/full" "0, the new version" \
  "status $st, file $(cmp -s edit.jsonl want.jsonl && echo "= new version" || echo "NOT the new version")" $ok

# The file size limit: the temporary file cannot grow to the mission's size (EFBIG).
size_kib=$(( $(stat -c %s m.jsonl) / 1024 ))
(trap '' XFSZ; ulimit -f $((size_kib / 2)); exec mission-edit -i m.jsonl add --ne-m 99 0 --alt-m 10) 2>err
after "in-place: file size limit (EFBIG)" "ulimit -f $((size_kib / 2)); mission-edit -i m.jsonl add ..." 74 $? .
{ (ulimit -f $((size_kib / 2)); exec mission-edit -i m.jsonl add --ne-m 99 0 --alt-m 10) 2>err; } 2>/dev/null
st=$?
# killed by SIGXFSZ (153) mid-write: the file is unchanged; the temporary stays (as after kill -9).
left=$(find . -maxdepth 1 -name '.m.jsonl.*' | wc -l)
ok=1; cmp -s m.jsonl before.jsonl && [ $st = 153 ] && ok=0
result "in-place: killed by SIGXFSZ mid-write" "ulimit -f $((size_kib / 2)); mission-edit -i m.jsonl add ..." "153, file unchanged" "status $st, file $(cmp -s m.jsonl before.jsonl && echo unchanged || echo CHANGED), $left temporary left" $ok
# The next edit removes the temporary the killed one left (it holds no lock).
mission-edit -i m.jsonl add --ne-m 99 0 --alt-m 10 2>err; st=$?
left2=$(find . -maxdepth 1 -name '.m.jsonl.*' | wc -l)
ok=1; [ $st = 0 ] && [ "$left" = 1 ] && [ "$left2" = 0 ] && ok=0
result "in-place: next edit after a killed one" "mission-edit -i m.jsonl add ..." "0, the stale temporary removed" "status $st, $left2 temporary left" $ok
cp before.jsonl m.jsonl

# Full and read-only file systems (tmpfs), in a private mount namespace.
if unshare -m true 2>/dev/null; then
  mkdir -p mnt
  cat >ns.sh <<NS
set -u
mount -t tmpfs -o size=64k tmpfs mnt || exit 9
cp m.jsonl mnt/m.jsonl
dd if=/dev/zero of=mnt/fill bs=1k count=100 2>/dev/null
mission-edit -i mnt/m.jsonl add --ne-m 99 0 --alt-m 10 2>err.full; echo \$? >st.full
find mnt -maxdepth 1 -name '.m.jsonl.*' | wc -l >left.full; cp mnt/m.jsonl full.jsonl
rm mnt/fill
mount -o remount,ro mnt
mission-edit -i mnt/m.jsonl add --ne-m 99 0 --alt-m 10 2>err.ro; echo \$? >st.ro
cp mnt/m.jsonl ro.jsonl
NS
  unshare -m bash ns.sh
  for k in full ro; do
    want=74; label="in-place: disk full (tmpfs)"; cmd="mission-edit -i FULL/m.jsonl add ..."
    [ $k = ro ] && { want=73; label="in-place: read-only directory (tmpfs ro)"; cmd="mission-edit -i RO/m.jsonl add ..."; }
    cp err.$k err
    st=$(cat st.$k 2>/dev/null || echo none)
    how=CHANGED; cmp -s $k.jsonl before.jsonl && how=unchanged
    left=$(cat left.$k 2>/dev/null || echo 0)
    ok=1; [ "$st" = $want ] && [ $how = unchanged ] && [ "$left" = 0 ] && ok=0
    result "$label" "$cmd" "$want, file unchanged, no temporary left" "status $st, file $how, $left temporary, \"$(lines_of err)\"" $ok
  done
else
  skip "in-place: disk full (tmpfs)" "unshare -m not permitted here"
  skip "in-place: read-only directory (tmpfs ro)" "unshare -m not permitted here"
fi

# An unwritable directory by permission (not enforced for root, so only as another user).
if [ "$(id -u)" != 0 ]; then
  mkdir ro && cp before.jsonl ro/m.jsonl && chmod 555 ro
  mission-edit -i ro/m.jsonl add --ne-m 99 0 --alt-m 10 2>err; after "in-place: directory mode 555" "mission-edit -i ro/m.jsonl add ..." 73 $? ro
  chmod 755 ro
else
  skip "in-place: directory mode 555" "running as root, where the mode does not stop writes (the tmpfs ro case covers it)"
fi
finish
