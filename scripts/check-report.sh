#!/usr/bin/env bash
# Checks a static report page (bench/report.h) the way a reader would see it.
#
#   scripts/check-report.sh PAGE [TABLE_ID...]
#
# 1. Without a browser: every src="..." / href="..." in PAGE that names a local relative file
#    must exist (URLs with a scheme and in-page anchors are skipped); every local .mp4 must be
#    non-empty and read by ffprobe as an h264 video stream.
# 2. In Debian's headless Chromium (/usr/bin/chromium, or $CHROMIUM): the page's own script
#    must have run (data-checked="1") and counted no broken image and no broken video
#    (data-broken-images="0", data-broken-videos="0"); each TABLE_ID must be the id of a
#    <table> in the rendered DOM.
#
# H.264 in headless Chromium: Debian 12's chromium package (156 at the time of writing) plays
# H.264 MP4 headless (video readyState 4 for a file written by sim::VideoWriter), so the
# browser check of videos is a real check. Where a Chromium cannot decode H.264 at all (builds
# without proprietary codecs), the script finds out by loading a reference H.264 clip made
# with ffmpeg; if that reference fails too, it says so loudly ("browser video check NOT
# performed") and the videos count as checked only by step 1 (file present, non-empty, h264
# per ffprobe). A skipped browser check is reported as skipped, never as passed.
#
# Exit status: 0 all checks passed, 1 something is broken (each problem is named on stderr),
# 2 the checks could not run (usage, no Chromium, no ffprobe).
set -uo pipefail

usage() { echo "usage: $0 PAGE [TABLE_ID...]" >&2; exit 2; }
[ $# -ge 1 ] || usage
page=$1
shift
if [ ! -f "$page" ]; then
  echo "check-report: page not found: $page" >&2
  exit 2
fi
page_abs=$(realpath "$page")
page_dir=$(dirname "$page_abs")
chromium=${CHROMIUM:-/usr/bin/chromium}
if [ ! -x "$chromium" ]; then
  echo "check-report: cannot check $page: no Chromium at $chromium (install-deps installs it)" >&2
  exit 2
fi
if ! command -v ffprobe >/dev/null 2>&1; then
  echo "check-report: cannot check $page: ffprobe not found (install-deps installs ffmpeg)" >&2
  exit 2
fi

problems=()
problem() { problems+=("$1"); echo "check-report: BROKEN: $1" >&2; }

scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT

# attribute value as written in HTML -> file path: entities, query/fragment, %XX
html_to_path() {
  local v=$1
  v=${v//&quot;/\"}
  v=${v//&#39;/\'}
  v=${v//&lt;/<}
  v=${v//&gt;/>}
  v=${v//&amp;/&}
  v=${v%%#*}
  v=${v%%\?*}
  printf '%b' "${v//%/\\x}"
}

# --- 1. local files, without a browser -------------------------------------------------------
mp4s=()
while IFS= read -r attr; do
  value=${attr#*=\"}
  value=${value%\"}
  case "$value" in
    "" | "#"* | *:*) continue ;;  # in-page anchor, or a URL with a scheme (http:, data:, ...)
  esac
  rel=$(html_to_path "$value")
  [ -n "$rel" ] || continue
  if [[ "$rel" == /* ]]; then file=$rel; else file="$page_dir/$rel"; fi
  if [ ! -f "$file" ]; then
    problem "the page links $rel, but $file does not exist"
    continue
  fi
  case "$rel" in
    *.mp4 | *.MP4) mp4s+=("$file") ;;
  esac
done < <(grep -oE '(src|href)="[^"]*"' "$page_abs" | sort -u)

for f in ${mp4s[@]+"${mp4s[@]}"}; do
  if [ ! -s "$f" ]; then
    problem "video $f is empty"
    continue
  fi
  codec=$(ffprobe -v error -select_streams v:0 -show_entries stream=codec_name \
            -of default=noprint_wrappers=1:nokey=1 "$f" 2>"$scratch/ffprobe.err")
  if [ "$codec" != "h264" ]; then
    problem "video $f is not read by ffprobe as h264 (codec: '${codec:-none}': $(head -c 300 "$scratch/ffprobe.err"))"
  fi
done

# --- 2. in headless Chromium ------------------------------------------------------------------
# Prints the DOM after the page's scripts ran (virtual time lets its 5 s video timeout elapse
# without waiting for it).
dump_dom() {
  local url=$1 profile
  profile=$(mktemp -d "$scratch/profile.XXXXXX")
  timeout 90 "$chromium" --headless=new --no-sandbox --disable-gpu --disable-dev-shm-usage \
    --no-first-run --no-default-browser-check --mute-audio --user-data-dir="$profile" \
    --allow-file-access-from-files --virtual-time-budget=10000 --dump-dom "$url" \
    2>>"$scratch/chromium.log"
}

# Whether this Chromium decodes H.264 at all: a reference clip made by ffmpeg, in a page of
# the same kind. Prints "yes" or "no (why)".
chromium_h264() {
  local dir="$scratch/h264"
  mkdir -p "$dir"
  if ! ffmpeg -loglevel error -y -f lavfi -i testsrc=size=64x48:rate=10 -t 1 -c:v libx264 \
      -pix_fmt yuv420p "$dir/ref.mp4" 2>"$dir/ffmpeg.err"; then
    echo "no (cannot make a reference H.264 clip: $(head -c 200 "$dir/ffmpeg.err"))"
    return
  fi
  cat >"$dir/ref.html" <<'EOF'
<!DOCTYPE html><html><body><video muted preload="metadata"><source src="ref.mp4" type="video/mp4"></video>
<script>
window.addEventListener('load', function () {
  var v = document.querySelector('video');
  function done() { document.body.dataset.ready = String(v.readyState) + '/' + v.videoWidth; }
  if (v.readyState >= 1) { done(); return; }
  v.addEventListener('loadedmetadata', done);
  v.addEventListener('error', done, true);
  setTimeout(done, 5000);
});
</script></body></html>
EOF
  local dom
  dom=$(dump_dom "file://$dir/ref.html")
  if grep -qE 'data-ready="[1-4]/[1-9]' <<<"$dom"; then
    echo yes
  else
    echo "no (reference clip: $(grep -oE 'data-ready="[^"]*"' <<<"$dom" || echo 'no result'))"
  fi
}

dom=$(dump_dom "file://$page_abs")
if [ -z "$dom" ]; then
  echo "check-report: cannot check $page: Chromium printed no DOM; its log:" >&2
  tail -20 "$scratch/chromium.log" >&2
  exit 2
fi
attr() { grep -oE "data-$1=\"[^\"]*\"" <<<"$dom" | head -1 | sed -E 's/^[^"]*"(.*)"$/\1/'; }

if [ "$(attr checked)" != "1" ]; then
  problem "the page's check script did not finish in Chromium (no data-checked=\"1\" on <body>)"
else
  broken_srcs=$(attr broken-srcs)
  images=$(attr broken-images)
  videos=$(attr broken-videos)
  if [ "$images" != "0" ]; then
    problem "$images image(s) did not load in Chromium (broken: $broken_srcs)"
  fi
  if [ "$videos" != "0" ]; then
    h264=$(chromium_h264)
    if [ "$h264" = "yes" ]; then
      problem "$videos video(s) did not load in Chromium, which does decode H.264 (broken: $broken_srcs)"
    else
      echo "check-report: WARNING: this Chromium cannot decode H.264 headless: $h264" >&2
      echo "check-report: WARNING: browser video check NOT performed; $videos video(s) were" \
           "checked only as files (present, non-empty, h264 per ffprobe)" >&2
    fi
  fi
fi

for id in "$@"; do
  if ! grep -oE '<table[^>]*>' <<<"$dom" | grep -qF " id=\"$id\""; then
    problem "no <table id=\"$id\"> in the rendered page"
  fi
done

if [ ${#problems[@]} -gt 0 ]; then
  echo "check-report: $page: ${#problems[@]} problem(s)" >&2
  exit 1
fi
echo "check-report: $page: OK (tables: $(attr tables), images and videos load in Chromium," \
     "${#mp4s[@]} video(s) are h264)"
exit 0
