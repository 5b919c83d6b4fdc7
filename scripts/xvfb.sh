# Sourced by the window tests: starts a virtual X server (1280×800) on a display it picks itself
# (free, unlike a guessed number) and reports once it accepts connections; exports DISPLAY and
# sets $xvfb to its process. Fails, after 30 s at most, when none starts.
start_xvfb() {
    local fifo number=""
    fifo=$(mktemp -u)
    mkfifo "$fifo"
    # -noreset: the server would otherwise reset whenever its last client leaves (between two runs
    # of the viewer), and a client connecting during the reset is refused.
    Xvfb -displayfd 3 -noreset -screen 0 1280x800x24 -nolisten tcp 3>"$fifo" >/dev/null 2>&1 &
    xvfb=$!
    read -r -t 30 number < "$fifo" || true
    rm -f "$fifo"
    [ -n "$number" ] || { echo "no virtual X server started (Xvfb -displayfd)" >&2; return 1; }
    export DISPLAY=":$number"
}
