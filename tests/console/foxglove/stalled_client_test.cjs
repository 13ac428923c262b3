// A Foxglove client that never reads must not slow the console or its link. fogbot-console drives
// the fake server's robot for 16 s (one drive: a datagram every 20 ms) with its live view served to
// a client that reads everything; a second run adds a raw WebSocket client that does the upgrade,
// subscribes to every channel and never reads again. The console's send timing is compared between
// the runs: the gaps between the drives the fake robot receives (kernel arrival times) and the
// console's own tick lateness. The stalled client's frames must be dropped (images first) and the
// client closed after the stall time-out, while the reading client keeps getting telemetry.
// Prints the figures as one JSON line ("figures").
//   node stalled_client_test.cjs BIN_DIR TEST_BIN_DIR WORK_DIR
const crypto = require("crypto");
const fs = require("fs");
const net = require("net");
const path = require("path");
const h = require("./harness.cjs");

const DRIVE_S = 16;

// A masked client text frame (RFC 6455 section 5.2), payload under 64 KiB.
function maskedText(text) {
  const payload = Buffer.from(text);
  const header = payload.length < 126 ? Buffer.from([0x81, 0x80 | payload.length])
                                      : Buffer.from([0x81, 0x80 | 126, payload.length >> 8, payload.length & 0xff]);
  const mask = crypto.randomBytes(4);
  const masked = Buffer.alloc(payload.length);
  for (let i = 0; i < payload.length; i++) masked[i] = payload[i] ^ mask[i % 4];
  return Buffer.concat([header, mask, masked]);
}

// Upgrades by hand, subscribes to channels 1..9, then stops reading (the socket is paused, so the
// kernel's receive buffer fills and the console's writes to it stall).
function stalledClient(url) {
  const { hostname, port } = new URL(url);
  return new Promise((resolve, reject) => {
    const socket = net.connect(Number(port), hostname);
    let got = Buffer.alloc(0);
    socket.on("error", () => {});  // the console closes it in the end
    socket.on("connect", () => {
      socket.write(`GET / HTTP/1.1\r\nHost: ${hostname}:${port}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n` +
                   `Sec-WebSocket-Key: ${crypto.randomBytes(16).toString("base64")}\r\nSec-WebSocket-Version: 13\r\n` +
                   "Sec-WebSocket-Protocol: foxglove.websocket.v1\r\n\r\n");
    });
    const onData = (chunk) => {
      got = Buffer.concat([got, chunk]);
      if (!got.includes("\r\n\r\n")) return;
      socket.off("data", onData);
      if (!got.toString("latin1").startsWith("HTTP/1.1 101")) return reject(new Error("no upgrade: " + got));
      const subscriptions = Array.from({ length: 9 }, (_, i) => ({ id: i, channelId: i + 1 }));
      socket.write(maskedText(JSON.stringify({ op: "subscribe", subscriptions })));
      socket.pause();
      resolve(socket);
    };
    socket.on("data", onData);
  });
}

async function run({ bin, tbin, work }, key, name, withStalled) {
  const script = path.join(work, name + ".fbs");
  fs.writeFileSync(script, `wait until state stopped within 5s\ndrive 0.3 0 for ${DRIVE_S}s\n`);
  const fake = await h.startFake(tbin, work, name, key);
  const console_ = await h.startConsole(bin, work, name, [
    "--server", `127.0.0.1:${fake.port}`, "--key", key, "--robot", "1001", "--script", script, "--headless",
    "--foxglove", "127.0.0.1:0", "--report", path.join(work, name + ".json")]);
  const reader = h.connect(console_.url);
  await h.until(() => reader.serverInfo && reader.channels.length >= 9, 5000, "the reading client's channels");
  reader.subscribeAll();
  const stalled = withStalled ? await stalledClient(console_.url) : null;
  const code = await console_.done;
  const telemetry = reader.of("/robot/telemetry").map((m) => Number(m.timestamp / 1000000n));
  reader.client.close();
  if (stalled) stalled.destroy();
  const robot = await fake.stop();
  const report = JSON.parse(fs.readFileSync(path.join(work, name + ".json"), "utf8"));
  // The reading client's longest wait for telemetry during the drive (20 Hz: 50 ms apart).
  let telemetryGapMs = 0;
  for (let i = 1; i < telemetry.length; i++) telemetryGapMs = Math.max(telemetryGapMs, telemetry[i] - telemetry[i - 1]);
  return { code, robot, report, telemetryGapMs, telemetry: telemetry.length };
}

async function main() {
  const dirs = h.args();
  const key = h.keygen(dirs.bin, dirs.work);
  const base = await run(dirs, key, "baseline", false);
  const stall = await run(dirs, key, "stalled", true);
  const figures = {};
  for (const [name, r] of [["baseline", base], ["stalled", stall]]) {
    figures[name] = { drive_gap_ms: r.robot.drive_gap_ms, tick: r.report.tick, reader_telemetry: r.telemetry,
                      reader_telemetry_gap_ms: r.telemetryGapMs, foxglove: r.report.foxglove };
  }
  console.log("figures " + JSON.stringify(figures));
  h.check(base.code === 0 && stall.code === 0, "both runs' scripts passed", `${base.code} ${stall.code}`);
  // A drive every 20 ms for 16 s: about 800 gaps in each run.
  h.check(base.robot.drive_gap_ms.count > 700 && stall.robot.drive_gap_ms.count > 700, "about 800 drives in each run",
          `${base.robot.drive_gap_ms.count} ${stall.robot.drive_gap_ms.count}`);
  // A console that waited on the stalled client would stop sending altogether (gaps of seconds). On a
  // busy 2-core machine the scheduling noise of both runs is a few milliseconds; the stalled client
  // may add at most 10 ms to the 99th percentile gap, and no gap may reach 100 ms.
  h.check(stall.robot.drive_gap_ms.p99 <= base.robot.drive_gap_ms.p99 + 10,
          "the stalled client adds under 10 ms to the 99th percentile send gap",
          `${base.robot.drive_gap_ms.p99} -> ${stall.robot.drive_gap_ms.p99} ms`);
  h.check(stall.robot.drive_gap_ms.max < 100, "no send gap reaches 100 ms with the stalled client",
          `${stall.robot.drive_gap_ms.max} ms`);
  h.check(stall.report.tick.max_late_us < 100000, "no console tick ran 100 ms late", stall.report.tick.max_late_us);
  const fox = stall.report.foxglove;
  h.check(fox.images_dropped > 0, "the stalled client's images were dropped", fox.images_dropped);
  h.check(fox.clients_stalled === 1, "the stalled client was closed after the stall time-out", fox.clients_stalled);
  h.check(base.report.foxglove.images_dropped === 0 && base.report.foxglove.telemetry_dropped === 0,
          "a reading client loses nothing", JSON.stringify(base.report.foxglove));
  h.check(stall.telemetryGapMs < 500, "the reading client kept getting telemetry beside the stalled one",
          `longest gap ${stall.telemetryGapMs} ms`);
  h.finish();
}

main().catch((error) => {
  console.log("FAIL: " + error.message);
  process.exit(1);
});
