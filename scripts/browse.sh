#!/usr/bin/env bash
# make browse / make browse-web: every recording (*.rrd) under RUN in Rerun's viewer.
#   scripts/browse.sh native|web RUN RERUN_BINARY
# native opens the desktop viewer where there is a display; without one (or with web) the web
# viewer serves on 127.0.0.1 only ($WEB_PORT for the page, $GRPC_PORT for the data it streams),
# and one line says where, with the ssh tunnel that reaches it from another machine.
set -euo pipefail
mode=${1:?native or web} run=${2:?RUN} rerun=${3:?the rerun binary}
WEB_PORT=${WEB_PORT:-9090}
GRPC_PORT=${GRPC_PORT:-9876}
mapfile -t files < <(find "$run" -name '*.rrd' 2>/dev/null | sort)
if [ ${#files[@]} -eq 0 ]; then
  echo "browse: no recording (*.rrd) under RUN=$run; a run writes one with rerun=save (the default)" >&2
  exit 2
fi
export CI=1  # no analytics banner on a first run: rerun has no variable of its own for it, CI=1 turns analytics off
why=""
if [ "$mode" = native ]; then
  if [ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ]; then
    exec "$rerun" "${files[@]}"
  fi
  why="no display here, so the web viewer: "
fi
url="http://localhost:$WEB_PORT/?url=rerun%2Bhttp%3A%2F%2Flocalhost%3A$GRPC_PORT%2Fproxy"
echo "browse: $why${#files[@]} recording(s) at $url (from another machine: ssh -L $WEB_PORT:localhost:$WEB_PORT" \
     "-L $GRPC_PORT:localhost:$GRPC_PORT $(hostname), then open it there); Ctrl-C stops"
RUST_LOG=warn exec "$rerun" --serve-web --bind 127.0.0.1 --web-viewer-port "$WEB_PORT" --port "$GRPC_PORT" "${files[@]}"
