#!/usr/bin/env bash
# Every program: --help exits 0 and documents its flags; an unknown flag exits 2 with a clear error.
set -u
bin=$1
status=0
for p in fogbot-keygen fogbot-server fogbot-edge fogbot-console fogbot-sim fogbot-scenario fogbot-netem fogbot-calibrate fogbot-detector; do
  help=$("$bin/$p" --help 2>&1)
  rc=$?
  if [[ $rc -ne 0 ]] || ! grep -q -- '--' <<<"$help"; then
    echo "FAIL $p --help: exit $rc"; status=1; continue
  fi
  err=$("$bin/$p" --no-such-flag 2>&1 >/dev/null)
  rc=$?
  if [[ $rc -ne 2 ]] || ! grep -qi 'no-such-flag' <<<"$err"; then
    echo "FAIL $p --no-such-flag: exit $rc, said: $err"; status=1; continue
  fi
  echo "ok   $p"
done
# A bad value names the flag, and a key file readable by others is refused.
err=$("$bin/fogbot-server" --keys /nonexistent 2>&1); rc=$?
[[ $rc -eq 2 ]] && grep -q 'not found' <<<"$err" || { echo "FAIL server with a missing key dir: $rc $err"; status=1; }
tmp=$(mktemp -d)
"$bin/fogbot-keygen" --id 100 --role robot --out "$tmp/r.key" 2>/dev/null
chmod 644 "$tmp/r.key"
err=$("$bin/fogbot-edge" --key "$tmp/r.key" --duration-s 1 2>&1); rc=$?
[[ $rc -ne 0 ]] && grep -q 'chmod 600' <<<"$err" || { echo "FAIL edge accepted a world-readable key: $rc $err"; status=1; }
# A missing camera device, an unreadable camera model, calibration without a board: exit 2 with the reason.
chmod 600 "$tmp/r.key"
err=$("$bin/fogbot-edge" --key "$tmp/r.key" --camera /dev/video97 --duration-s 1 2>&1); rc=$?
[[ $rc -eq 2 ]] && grep -q 'cannot be opened' <<<"$err" || { echo "FAIL edge with a missing camera: $rc $err"; status=1; }
err=$("$bin/fogbot-edge" --key "$tmp/r.key" --camera-model "$tmp/none.json" --duration-s 1 2>&1); rc=$?
[[ $rc -eq 2 ]] && grep -q 'none.json: cannot be read' <<<"$err" || { echo "FAIL edge with a missing model: $rc $err"; status=1; }
mkdir "$tmp/empty"
err=$("$bin/fogbot-calibrate" --images "$tmp/empty" --out "$tmp/cam.json" 2>&1); rc=$?
[[ $rc -eq 2 ]] && grep -q 'no .png' <<<"$err" || { echo "FAIL calibrate on an empty folder: $rc $err"; status=1; }
err=$("$bin/fogbot-calibrate" --images "$tmp/nowhere" --out "$tmp/cam.json" 2>&1); rc=$?
[[ $rc -eq 2 ]] && grep -q 'not a folder' <<<"$err" || { echo "FAIL calibrate on a missing folder: $rc $err"; status=1; }

# fogbot-server --cluster: a bad server URL, a bad replica count and a key directory without this
# node's own key (role server) are refused at start-up, naming the reason, before any NATS call.
mkdir -p "$tmp/keys"
"$bin/fogbot-keygen" --id 2 --role server --out "$tmp/keys/node2.key" 2>/dev/null
err=$("$bin/fogbot-server" --keys "$tmp/keys" --server-id 2 --cluster 127.0.0.1:4222 2>&1); rc=$?
[[ $rc -eq 2 ]] && grep -q 'nats://HOST:PORT' <<<"$err" || { echo "FAIL server with a bad --cluster URL: $rc $err"; status=1; }
err=$("$bin/fogbot-server" --keys "$tmp/keys" --server-id 2 --cluster nats://127.0.0.1:4222,, 2>&1); rc=$?
[[ $rc -eq 2 ]] && grep -q 'empty server' <<<"$err" || { echo "FAIL server with an empty --cluster part: $rc $err"; status=1; }
err=$("$bin/fogbot-server" --keys "$tmp/keys" --server-id 2 --cluster nats://127.0.0.1:4222 --cluster-replicas 9 2>&1); rc=$?
[[ $rc -eq 2 ]] && grep -q 'cluster-replicas' <<<"$err" || { echo "FAIL server with --cluster-replicas 9: $rc $err"; status=1; }
err=$("$bin/fogbot-server" --keys "$tmp/keys" --server-id 3 --cluster nats://127.0.0.1:4222 2>&1); rc=$?
[[ $rc -eq 2 ]] && grep -q 'role server for --server-id 3' <<<"$err" || { echo "FAIL server in cluster mode without its own key: $rc $err"; status=1; }
err=$("$bin/fogbot-server" --keys "$tmp/keys" --server-id 2 --cluster nats://127.0.0.1:4222 --cluster-prefix a.b 2>&1); rc=$?
[[ $rc -eq 2 ]] && grep -q 'prefix' <<<"$err" || { echo "FAIL server with a bad --cluster-prefix: $rc $err"; status=1; }

# Detection workers: offload needs --cluster; a worker refuses a bad URL, a key directory with no
# node key (role server) and a bad queue bound, naming the reason, before any NATS call.
err=$("$bin/fogbot-server" --keys "$tmp/keys" --server-id 2 --detect-offload always 2>&1); rc=$?
[[ $rc -eq 2 ]] && grep -q 'needs --cluster' <<<"$err" || { echo "FAIL server offloading without --cluster: $rc $err"; status=1; }
err=$("$bin/fogbot-detector" --nats 127.0.0.1:4222 --keys "$tmp/keys" 2>&1); rc=$?
[[ $rc -eq 2 ]] && grep -q 'nats://HOST:PORT' <<<"$err" || { echo "FAIL detector with a bad --nats URL: $rc $err"; status=1; }
err=$("$bin/fogbot-detector" --nats nats://127.0.0.1:4222 --keys "$tmp/keys" --max-pending 0 2>&1); rc=$?
[[ $rc -eq 2 ]] && grep -q 'max-pending' <<<"$err" || { echo "FAIL detector with --max-pending 0: $rc $err"; status=1; }
err=$("$bin/fogbot-detector" --nats nats://127.0.0.1:4222 --keys "$tmp/keys" --pipelines 17 2>&1); rc=$?
[[ $rc -eq 2 ]] && grep -q 'pipelines must be in' <<<"$err" || { echo "FAIL detector with --pipelines 17: $rc $err"; status=1; }
err=$("$bin/fogbot-detector" --nats nats://127.0.0.1:4222 --keys "$tmp/keys" --report "$tmp/no-such-dir/r.json" 2>&1); rc=$?
[[ $rc -eq 2 ]] && grep -q 'does not exist' <<<"$err" || { echo "FAIL detector with an unwritable --report: $rc $err"; status=1; }
mkdir -p "$tmp/robot-keys"
cp "$tmp/r.key" "$tmp/robot-keys/"
err=$("$bin/fogbot-detector" --nats nats://127.0.0.1:4222 --keys "$tmp/robot-keys" 2>&1); rc=$?
[[ $rc -eq 2 ]] && grep -q 'role server' <<<"$err" || { echo "FAIL detector without node keys: $rc $err"; status=1; }
rm -rf "$tmp"
exit $status
