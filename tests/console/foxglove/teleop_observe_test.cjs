// Driving from Foxglove and watching without driving, against the fake server:
// - with --foxglove-teleop, a client advertises /cmd_vel (geometry_msgs/Twist, JSON) as the Teleop
//   panel does and publishes a twist at 10 Hz for 1 s: the robot gets drives for that second plus
//   the hold time, then the console's 3-copy stop, exactly as after a released key;
// - without it, the same client is refused and nothing reaches the robot;
// - an --observe console serves the live view and, through its whole run and its shutdown by
//   SIGINT, sends the robot nothing but hello, ping and pong.
//   node teleop_observe_test.cjs BIN_DIR TEST_BIN_DIR WORK_DIR
const fs = require("fs");
const path = require("path");
const h = require("./harness.cjs");

const TWIST = new TextEncoder().encode(JSON.stringify({ linear: { x: 0.3, y: 0, z: 0 }, angular: { x: 0, y: 0, z: 0 } }));

async function publishTwists(client, count, periodMs) {
  const channel = client.client.advertise({ topic: "/cmd_vel", encoding: "json", schemaName: "geometry_msgs/Twist" });
  for (let i = 0; i < count; i++) {
    client.client.sendMessage(channel, TWIST);
    await h.sleep(periodMs);
  }
}

async function teleop({ bin, tbin, work }, key, enabled) {
  const name = enabled ? "teleop" : "noteleop";
  const fake = await h.startFake(tbin, work, name, key);
  const flags = ["--server", `127.0.0.1:${fake.port}`, "--key", key, "--robot", "1001", "--headless",
                 "--duration-s", "4", "--foxglove", "127.0.0.1:0", "--report", path.join(work, name + ".json")];
  if (enabled) flags.push("--foxglove-teleop");
  const console_ = await h.startConsole(bin, work, name, flags);
  const client = h.connect(console_.url);
  await h.until(() => client.serverInfo && client.channels.length >= 9, 5000, "serverInfo");
  await h.until(() => console_.stderr().includes("session up"), 5000, "the console's session");
  h.check(client.serverInfo.capabilities.includes("clientPublish") === enabled,
          `clientPublish ${enabled ? "offered" : "not offered"}`, JSON.stringify(client.serverInfo.capabilities));
  // 11 twists, one every 100 ms: the last at 1.0 s, held for 300 ms more.
  await publishTwists(client, 11, 100);
  const code = await console_.done;
  client.client.close();
  const robot = await fake.stop();
  const report = JSON.parse(fs.readFileSync(path.join(work, name + ".json"), "utf8"));
  h.check(code === 0, `${name}: the console exited 0`, code);
  const drives = robot.received.drive ?? 0;
  if (enabled) {
    // 1.0 s of twists + 0.3 s of hold at 50 Hz = about 65 drives (the loaded machine's scheduling
    // of the 100 ms publisher moves it by a few).
    h.check(drives >= 50 && drives <= 80, "the Teleop twists became about 65 drives", drives);
    h.check(Math.abs(robot.drive_max_linear_mps - 0.3) < 1e-6, "at the twist's 0.3 m/s", robot.drive_max_linear_mps);
    // The drive's end and the shutdown at --duration-s each send a 3-copy stop: 6 in all.
    h.check(robot.stop_copies_max === 3 && robot.received.stop === 6,
            "silence ended the drive with the 3-copy stop (then the shutdown's own)", JSON.stringify(robot.received));
    h.check(report.foxglove.twists.received === 11 && report.foxglove.twists.rejected === 0,
            "the report counts 11 twists", JSON.stringify(report.foxglove.twists));
  } else {
    h.check(drives === 0 && robot.received.stop === 3, "without --foxglove-teleop no twist drives (only the shutdown's stop)",
            JSON.stringify(robot.received));
    h.check(client.statuses.some((s) => s.message.includes("--foxglove-teleop")),
            "the client is told why", JSON.stringify(client.statuses));
  }
}

async function observe({ bin, tbin, work }, key) {
  const fake = await h.startFake(tbin, work, "observe", key);
  const console_ = await h.startConsole(bin, work, "observe", [
    "--server", `127.0.0.1:${fake.port}`, "--key", key, "--robot", "1001", "--observe", "--headless",
    "--foxglove", "127.0.0.1:0", "--report", path.join(work, "observe.json")]);
  const client = h.connect(console_.url);
  await h.until(() => client.serverInfo && client.channels.length >= 9, 5000, "serverInfo");
  h.check(client.serverInfo.metadata.mode === "observe", "serverInfo says the console observes");
  client.subscribeAll();
  const times = await h.until(() => {
    const t = client.of("/robot/telemetry").map((m) => m.json.robot_time_us);
    return t.length >= 10 && t;
  }, 10000, "ten telemetry messages");
  h.check(times.every((t, i) => i === 0 || t > times[i - 1]), "the observer's live view shows telemetry advancing");
  console_.child.kill("SIGINT");  // the shutdown path: a driving console sends its stop here
  const code = await console_.done;
  client.client.close();
  const robot = await fake.stop();
  h.check(code === 0, "the observer exited 0 on SIGINT", code);
  const kinds = Object.keys(robot.received).sort();
  h.check(kinds.every((k) => ["hello", "ping", "pong"].includes(k)),
          "the observer sent only hello, ping and pong", JSON.stringify(robot.received));
  const report = JSON.parse(fs.readFileSync(path.join(work, "observe.json"), "utf8"));
  const sent = Object.values(report.commands.sent).reduce((sum, n) => sum + n, 0);
  h.check(sent === 0, "its report counts no command sent", JSON.stringify(report.commands.sent));
}

async function main() {
  const dirs = h.args();
  const key = h.keygen(dirs.bin, dirs.work);
  await teleop(dirs, key, true);
  await teleop(dirs, key, false);
  await observe(dirs, key);
  h.finish();
}

main().catch((error) => {
  console.log("FAIL: " + error.message);
  process.exit(1);
});
