# Sourced by the validation scripts: find_dembeam ROOT sets DB to the dembeam binary that runs:
# $DEMBEAM, else ROOT/build-val/app/dembeam, else ROOT/build/app/dembeam; when none does, it is
# built into ROOT/build (Release, -j2).
find_dembeam() {
  local root="$1" c
  DB=""
  for c in "${DEMBEAM:-}" "$root/build-val/app/dembeam" "$root/build/app/dembeam"; do
    [ -n "$c" ] && [ -x "$c" ] && "$c" py-curves --help >/dev/null 2>&1 && DB="$c" && break
  done
  if [ -z "$DB" ]; then
    echo "run.sh: building dembeam into $root/build" >&2
    cmake -S "$root" -B "$root/build" -DCMAKE_BUILD_TYPE=Release > "$root/build.configure.log" 2>&1
    cmake --build "$root/build" -j2 --target dembeam
    DB="$root/build/app/dembeam"
  fi
}
