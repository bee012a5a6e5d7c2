#!/usr/bin/env bash
# A station end to end on 127.0.0.1: a FEMA pair (both horizontal components, scaled to counts
# by `generator device replay --counts`) written as miniSEED, served by a real SeedLink server
# (seedlink-rs-server, the `seedlink_feed` example) at 10 times real time, `generator device listen`
# publishing to Debian's mosquitto broker, `mosquitto_sub` subscribed. Checks:
#   * the messages on MQTT and in the gateway's file equal `generator device replay --json` of the
#     same records line for line, through a server killed (SIGKILL) mid-stream and started
#     again on its journal: the gateway reconnects, resumes at its sequence number and loses
#     no sample and gets none twice (no gap samples, no gap fault, no repeated samples);
#   * every alarm gives a CAP 1.2 alert (file and MQTT) whose required elements are present
#     (no OASIS schema offline here: the structure is checked with Python's ElementTree);
#   * a record lost before the server becomes the evaluator's gap fault at its first sample;
#   * an independent client (EarthScope's seedlink-client, libmseed decoding; .ci/seedlink_check.py)
#     reads the same packets before the kill and after the restart: every record of the file
#     once, under the same sequence numbers, its samples equal to the counts, and as many
#     records and samples as the gateway took.
# Usage: .ci/e2e-station.sh [GENERATOR] [SEEDLINK_FEED]  (default: target/debug/...)
set -euo pipefail
cd "$(dirname "$0")/.."
G=${1:-target/debug/generator}
FEED=${2:-target/debug/examples/seedlink_feed}
REC=../shared/records/fema-p695-far-field/RSN1111_KOBE_NIS000.AT2
for f in "$G" "$FEED" "$REC"; do
  [ -e "$f" ] || { echo "e2e-station: $f is missing (cargo test --workspace builds the binaries)" >&2; exit 1; }
done
if ! command -v mosquitto >/dev/null 2>&1 || ! command -v mosquitto_sub >/dev/null 2>&1; then
  apt-get update -qq
  apt-get -o DPkg::Lock::Timeout=600 install -y -qq --no-install-recommends mosquitto mosquitto-clients >/dev/null
fi
MOSQUITTO=$(command -v mosquitto || echo /usr/sbin/mosquitto)

# The independent client: EarthScope's seedlink-client (Python >= 3.11) with pymseed (libmseed),
# installed once per Python version under target/ from the wheelhouse of .ci/python.sh (the
# package index only for a wheel missing there). Without Python >= 3.11 and pip the check is
# skipped with a notice; under CI=true that is a failure.
SLC_PKGS=(seedlink-client==0.2.0 pymseed==1.0.1 cffi==2.1.1 pycparser==3.12 orjson==3.13.0)
slc_setup() {
  local py
  for py in python3 python3.13 python3.12 python3.11; do
    command -v "$py" >/dev/null 2>&1 || continue
    SLC_PY=$("$py" -c 'import sys; assert sys.version_info >= (3, 11); print(sys.executable)' 2>/dev/null) && break
  done
  [ -n "$SLC_PY" ] || { SLC_WHY="no Python >= 3.11"; return 1; }
  SLC_DIR=target/ci-seedlink-client-$("$SLC_PY" -c 'import sys; print("%d.%d" % sys.version_info[:2])')
  PYTHONPATH="$SLC_DIR" "$SLC_PY" -c 'import pymseed, seedlink_client as s; assert s.__version__ == "0.2.0"' 2>/dev/null && return 0
  "$SLC_PY" -m pip --version >/dev/null 2>&1 || { SLC_WHY="$SLC_PY has no pip"; return 1; }
  rm -rf "$SLC_DIR"
  local house="${XDG_CACHE_HOME:-$HOME/.cache}/derailment-python-ci"
  local pip=(env PIP_ROOT_USER_ACTION=ignore "$SLC_PY" -m pip --disable-pip-version-check -q)
  "${pip[@]}" install --no-index --find-links "$house" --target "$SLC_DIR" "${SLC_PKGS[@]}" 2>/dev/null && return 0
  "${pip[@]}" wheel -w "$house" "${SLC_PKGS[@]}" >&2 \
    && "${pip[@]}" install --no-index --find-links "$house" --target "$SLC_DIR" "${SLC_PKGS[@]}" >&2 \
    || { SLC_WHY="seedlink-client could not be installed"; return 1; }
}
SLC_PY= SLC_DONE=
if ! slc_setup; then
  [ "${CI:-}" = true ] && { echo "e2e-station: FAIL: $SLC_WHY: the independent SeedLink client cannot run" >&2; exit 1; }
  echo "e2e-station: NOTICE: $SLC_WHY: the independent SeedLink client check is skipped" >&2
  SLC_PY=
fi
slc() { PYTHONDONTWRITEBYTECODE=1 PYTHONPATH="$SLC_DIR" "$SLC_PY" .ci/seedlink_check.py "$@"; }

W=$(mktemp -d)
PIDS=()
cleanup() {
  for p in "${PIDS[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  rm -rf "$W"
}
trap cleanup EXIT
fail() { echo "e2e-station: FAIL: $*" >&2; exit 1; }
free_port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }
# wait_for FILE COMMAND...: until COMMAND succeeds (a 40 s guard against a hang)
wait_for() {
  local what=$1; shift
  # the probe's own complaints (a file not written yet) are not news: only the timeout is
  for _ in $(seq 400); do "$@" 2>/dev/null && return 0; sleep 0.1; done
  fail "timed out waiting for $what"
}

test_count() { [ "$("$1")" -ge "$2" ]; }

SL=$(free_port); MQ=$(free_port)
START=2027-01-15T08:00:00Z
# ground sensor, bridge at 2.9 Hz whose transverse axis is 30 degrees from the record's first
# component, 8 m/s2 PGA: caution and stop alarms
"$G" device replay "$REC" --second-component pair --azimuth 30 --mode ground --bridge-freq 2.9 --pga 8 \
  --rate 100 --heartbeat 1 --start-utc "$START" --json --counts "$W/counts.txt" > "$W/replay.jsonl" 2>/dev/null
N=$(wc -l < "$W/replay.jsonl")
ALARMS=$(grep -c '"type":"alarm"' "$W/replay.jsonl" || true)
[ "$ALARMS" -ge 2 ] || fail "the replay has $ALARMS alarms, expected caution and stop"
"$FEED" write "$W/counts.txt" --id XX.BR01.00.HN1,HN2 --rate 100 --start-utc "$START" --out "$W/station.mseed"
RECORDS=$(( $(stat -c %s "$W/station.mseed") / 512 ))

printf 'listener %s 127.0.0.1\nallow_anonymous true\npersistence false\n' "$MQ" > "$W/mosquitto.conf"
"$MOSQUITTO" -c "$W/mosquitto.conf" > "$W/mosquitto.log" 2>&1 & PIDS+=($!)
wait_for "mosquitto on port $MQ" bash -c "exec 3<>/dev/tcp/127.0.0.1/$MQ" 2>/dev/null
mosquitto_sub -h 127.0.0.1 -p "$MQ" -q 1 -t 'e2e/XX.BR01/b1' > "$W/mqtt.raw" & PIDS+=($!)
mosquitto_sub -h 127.0.0.1 -p "$MQ" -q 1 -t 'e2e/XX.BR01/b1/cap' -F '%t %l' > "$W/mqtt-cap.raw" & PIDS+=($!)
# both subscriptions stand once a probe on each topic has come back
probe() { mosquitto_pub -h 127.0.0.1 -p "$MQ" -q 1 -t "$1" -m probe; grep -q "$2" "$3"; }
wait_for "the MQTT subscription" probe e2e/XX.BR01/b1 '^probe$' "$W/mqtt.raw"
wait_for "the CAP subscription" probe e2e/XX.BR01/b1/cap ' 5$' "$W/mqtt-cap.raw"
mqtt_lines() { grep -vc '^probe$' "$W/mqtt.raw" || true; }
cap_lines() { grep -vc ' 5$' "$W/mqtt-cap.raw" || true; }

serve() { "$FEED" serve "$W/station.mseed" --port "$SL" --journal "$W/journal" --speed 10 >> "$W/feed.out" 2>> "$W/feed.err" & FEEDPID=$!; PIDS+=($FEEDPID); }
serve
wait_for "the server's first records" grep -q ready "$W/feed.out"
# the independent client reads the server live until it is killed
if [ -n "$SLC_PY" ]; then
  slc collect "127.0.0.1:$SL" XX_BR01 00HN1.D,00HN2.D "$W/slc-live.jsonl" --until-closed 2> "$W/slc-live.err" & SLCLIVE=$!; PIDS+=($SLCLIVE)
fi
"$G" device listen --server "127.0.0.1:$SL" --stream XX.BR01.00.HN1,HN2@0,90 --bridge b1:2.9:30 --mode ground \
  --rate 100 --heartbeat 1 --messages "$W/listen.jsonl" --mqtt "127.0.0.1:$MQ" --mqtt-prefix e2e \
  --cap-dir "$W/cap" --cap-sender e2e-gateway --cap-status test 2> "$W/listen.err" & LPID=$!; PIDS+=($LPID)
# kill the server half way through the records, start it again on its journal
pushed() { local p; p=$(cat "$W/journal/pushed" 2>/dev/null || true); [ "${p:-0}" -ge $((RECORDS / 2)) ]; }
[ -z "$SLC_PY" ] || wait_for "the independent client's first packet" test -s "$W/slc-live.jsonl"
wait_for "half the records pushed" pushed
kill -9 "$FEEDPID"
wait "$FEEDPID" 2>/dev/null || true
sleep 1
serve
# and reads the restarted server from its first record until it has every record of the file
if [ -n "$SLC_PY" ]; then
  wait_for "the restarted server" bash -c "exec 3<>/dev/tcp/127.0.0.1/$SL" 2>/dev/null
  slc collect "127.0.0.1:$SL" XX_BR01 00HN1.D,00HN2.D "$W/slc-full.jsonl" --expect "$W/station.mseed" 2> "$W/slc-full.err" & SLCFULL=$!; PIDS+=($SLCFULL)
fi
wait_for "the last record" grep -q done "$W/feed.out"
wait_for "$N messages from the gateway" bash -c "[ \$(wc -l < '$W/listen.jsonl') -ge $N ]"
wait_for "$N messages on MQTT" test_count mqtt_lines "$N"
wait_for "$ALARMS CAP alerts on MQTT" test_count cap_lines "$ALARMS"
kill -TERM "$LPID"
wait "$LPID" || fail "listen exited with status $?: $(cat "$W/listen.err")"
grep -q 'reconnected to' "$W/listen.err" || fail "no reconnection reported: $(cat "$W/listen.err")"
grep -q ' 0 gap samples' "$W/listen.err" || fail "samples lost: $(cat "$W/listen.err")"
grep -q ' 0 repeated samples dropped' "$W/listen.err" || fail "samples sent twice: $(cat "$W/listen.err")"

jq -c . "$W/replay.jsonl" > "$W/want.txt"
jq -c .message "$W/listen.jsonl" > "$W/got-file.txt"
grep -v '^probe$' "$W/mqtt.raw" | jq -c .message > "$W/got-mqtt.txt"
diff "$W/want.txt" "$W/got-file.txt" > /dev/null || { diff "$W/want.txt" "$W/got-file.txt" | head; fail "file messages differ from replay"; }
diff "$W/want.txt" "$W/got-mqtt.txt" > /dev/null || { diff "$W/want.txt" "$W/got-mqtt.txt" | head; fail "MQTT messages differ from replay"; }
grep -q '"type":"fault"' "$W/got-mqtt.txt" && grep '"type":"fault"' "$W/got-mqtt.txt" | grep -q '"gap"' && fail "a gap fault after the restart"

# the independent client read the same packets as the gateway, and the samples of the counts
if [ -n "$SLC_PY" ]; then
  wait "$SLCLIVE" || fail "seedlink-client before the kill: $(cat "$W/slc-live.err")"
  wait "$SLCFULL" || fail "seedlink-client after the restart: $(cat "$W/slc-full.err")"
  START_US=$(jq -rs 'map(select(.type == "time_base"))[0].utc_us' "$W/replay.jsonl")
  SLC_SAYS=$(slc compare --live "$W/slc-live.jsonl" --full "$W/slc-full.jsonl" --mseed "$W/station.mseed" \
    --counts "$W/counts.txt" --channels XX.BR01.00.HN1,XX.BR01.00.HN2 --start-utc-us "$START_US" \
    --gateway-err "$W/listen.err" --gateway-jsonl "$W/listen.jsonl") || fail "seedlink-client and the gateway differ"
  echo "$SLC_SAYS"
  SLC_DONE="; seedlink-client read the same packets"
fi

# CAP 1.2: one alert per alarm, required elements in order, dateTime with a numeric offset
CAPS=$(ls "$W/cap" | wc -l)
[ "$CAPS" -eq "$ALARMS" ] || fail "$CAPS CAP files for $ALARMS alarms"
[ "$(cap_lines)" -eq "$ALARMS" ] || fail "$(cap_lines) CAP alerts on MQTT for $ALARMS alarms"
python3 - "$W/cap" <<'EOF'
import os, re, sys
import xml.etree.ElementTree as ET
ns = "{urn:oasis:names:tc:emergency:cap:1.2}"
alert_req = ["identifier", "sender", "sent", "status", "msgType", "scope"]
info_req = ["category", "event", "urgency", "severity", "certainty"]
vocab = {"status": {"Actual", "Exercise", "System", "Test", "Draft"},
         "msgType": {"Alert", "Update", "Cancel", "Ack", "Error"},
         "scope": {"Public", "Restricted", "Private"}}
info_vocab = {"urgency": {"Immediate", "Expected", "Future", "Past", "Unknown"},
              "severity": {"Extreme", "Severe", "Moderate", "Minor", "Unknown"},
              "certainty": {"Observed", "Likely", "Possible", "Unlikely", "Unknown"}}
for name in sorted(os.listdir(sys.argv[1])):
    root = ET.parse(os.path.join(sys.argv[1], name)).getroot()
    assert root.tag == ns + "alert", (name, root.tag)
    tags = [c.tag[len(ns):] for c in root]
    assert tags[:len(alert_req)] == alert_req, (name, tags)
    for k, allowed in vocab.items():
        assert root.find(ns + k).text in allowed, (name, k)
    if root.find(ns + "scope").text == "Restricted":
        assert root.find(ns + "restriction") is not None, name
    assert re.fullmatch(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d[+-]\d\d:\d\d", root.find(ns + "sent").text), name
    assert not re.search(r"[ ,<&]", root.find(ns + "identifier").text), name
    info = root.find(ns + "info")
    itags = [c.tag[len(ns):] for c in info]
    pos = [itags.index(t) for t in info_req]
    assert pos == sorted(pos), (name, itags)
    for k, allowed in info_vocab.items():
        assert info.find(ns + k).text in allowed, (name, k)
print(f"CAP 1.2 structure: {len(os.listdir(sys.argv[1]))} alerts checked")
EOF

# a record lost before the server: the gap fault at the record's first sample
SL2=$(free_port)
"$FEED" serve "$W/station.mseed" --port "$SL2" --journal "$W/journal-gap" --speed 50 --skip-record 6 > "$W/feed-gap.out" 2>&1 & PIDS+=($!)
wait_for "the gap server's first records" grep -q ready "$W/feed-gap.out"
"$G" device listen --server "127.0.0.1:$SL2" --stream XX.BR01.00.HN1,HN2@0,90 --bridge b1:2.9:30 --mode ground \
  --rate 100 --heartbeat 1 --messages "$W/gap.jsonl" 2> "$W/gap.err" & GPID=$!; PIDS+=($GPID)
wait_for "the gap server's last record" grep -q done "$W/feed-gap.out"
SKIPPED=$(awk '/^skipped/ {print $3}' "$W/feed-gap.out")
gap_at() { jq -r 'select(.message.type == "fault" and (.message.raised | index("gap"))) | .message.utc' "$W/gap.jsonl" | grep -qx "$SKIPPED"; }
wait_for "the gap fault at $SKIPPED" gap_at
kill -TERM "$GPID"
wait "$GPID" || fail "listen (gap run) exited with status $?: $(cat "$W/gap.err")"
grep -Eq ' [1-9][0-9]* gap samples' "$W/gap.err" || fail "no gap samples counted: $(cat "$W/gap.err")"
echo "e2e-station: $N messages ($ALARMS alarms) equal to replay on MQTT and in the file through a server restart; $CAPS CAP alerts; a lost record is a gap fault${SLC_DONE:-}"
