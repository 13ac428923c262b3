// The live Foxglove view of fogbot-console against the fake server, with @foxglove/ws-protocol as
// the client: it connects with each subprotocol name (and is refused with neither), lists the
// channels, subscribes, decodes a camera frame and its annotations, and sees telemetry advance.
// The advertised foxglove.* schemas are checked against npm @foxglove/schemas, and the session's
// MCAP recording, read by @mcap/core, has the same channels and schemas as the live view.
//   node live_view_test.cjs BIN_DIR TEST_BIN_DIR WORK_DIR
const fs = require("fs");
const path = require("path");
const { McapStreamReader } = require("@mcap/core");
const foxgloveSchemas = require("@foxglove/schemas/jsonschema");
const h = require("./harness.cjs");

const EXPECTED = {
  "/console/command": "fogbot.console.Command",
  "/robot/telemetry": "fogbot.Telemetry",
  "/console/link": "fogbot.console.LinkStats",
  "/robot/pose": "foxglove.FrameTransform",
  "/server/detections": "fogbot.Detections",
  "/server/pickup": "fogbot.PickupStatus",
  "/robot/log": "foxglove.Log",
  "/robot/camera": "foxglove.CompressedImage",
  "/robot/camera/annotations": "foxglove.ImageAnnotations",
};

// Every property our schema declares exists in Foxglove's, with the same type where both give one,
// down through objects and array items. Returns the first difference, or null.
function schemaDifference(ours, theirs, where) {
  if (ours.type && theirs.type && ours.type !== theirs.type) return `${where}: type ${ours.type}, Foxglove's ${theirs.type}`;
  if (ours.items) {
    if (!theirs.items) return `${where}: Foxglove's is not an array`;
    return schemaDifference(ours.items, theirs.items, where + "[]");
  }
  for (const [name, property] of Object.entries(ours.properties ?? {})) {
    const other = theirs.properties?.[name];
    if (!other) return `${where}.${name}: not in Foxglove's schema`;
    const difference = schemaDifference(property, other, `${where}.${name}`);
    if (difference) return difference;
  }
  return null;
}

function readMcap(file) {
  const reader = new McapStreamReader({ validateCrcs: true });
  reader.append(new Uint8Array(fs.readFileSync(file)));
  const schemas = new Map(), channels = [], messages = new Map();
  const decoder = new TextDecoder();
  for (let record; (record = reader.nextRecord()); ) {
    if (record.type === "Schema") schemas.set(record.id, record);
    if (record.type === "Channel") channels.push(record);
    if (record.type === "Message") {
      const channel = channels.find((c) => c.id === record.channelId);
      const list = messages.get(channel.topic) ?? [];
      list.push(JSON.parse(decoder.decode(record.data)));
      messages.set(channel.topic, list);
    }
  }
  return {
    done: reader.done(),
    channels: channels.map((c) => ({ topic: c.topic, encoding: c.messageEncoding, schemaName: schemas.get(c.schemaId).name,
                                     schemaEncoding: schemas.get(c.schemaId).encoding,
                                     schema: decoder.decode(schemas.get(c.schemaId).data) })),
    messages,
  };
}

async function main() {
  const { bin, tbin, work } = h.args();
  const key = h.keygen(bin, work);
  const script = path.join(work, "drive.fbs");
  fs.writeFileSync(script, [
    "wait until state stopped within 5s",
    "drive 0.3 0 for 3s",
    "pickup start",
    "wait until pickup done within 5s",
    "estop",
    "expect estopped within 1s",
    "release",
    "wait 2s",
  ].join("\n") + "\n");
  const fake = await h.startFake(tbin, work, "live", key, ["--pickup-s", "1"]);
  const recording = path.join(work, "live.mcap");
  const console_ = await h.startConsole(bin, work, "live", [
    "--server", `127.0.0.1:${fake.port}`, "--key", key, "--robot", "1001", "--script", script, "--headless",
    "--foxglove", "127.0.0.1:0", "--record", recording, "--report", path.join(work, "live.json")]);

  // 1. foxglove.websocket.v1: server info, the channel list, every channel subscribed.
  const a = h.connect(console_.url);
  await h.until(() => a.serverInfo && a.channels.length >= 9, 5000, "serverInfo and advertise");
  h.check(a.ws.protocol === "foxglove.websocket.v1", "subprotocol foxglove.websocket.v1 accepted", a.ws.protocol);
  h.check(a.serverInfo.name === "fogbot-console" && a.serverInfo.metadata.robot === "1001",
          "serverInfo names the console and the robot", JSON.stringify(a.serverInfo));
  h.check(!a.serverInfo.capabilities.includes("clientPublish"), "no clientPublish without --foxglove-teleop");
  const advertised = Object.fromEntries(a.channels.map((c) => [c.topic, c.schemaName]));
  h.check(JSON.stringify(advertised) === JSON.stringify(EXPECTED), "the nine channels with their schema names",
          JSON.stringify(advertised));
  h.check(a.channels.every((c) => c.encoding === "json" && c.schemaEncoding === "jsonschema"),
          "every channel is JSON with a JSON Schema");
  a.subscribeAll();

  // 2. foxglove.sdk.v1, the newer name, is accepted too; neither name is refused.
  const b = h.connect(console_.url, ["foxglove.sdk.v1"]);
  await h.until(() => (b.serverInfo && b.channels.length >= 9) || b.error, 5000, "the foxglove.sdk.v1 client");
  h.check(b.ws.protocol === "foxglove.sdk.v1" && b.serverInfo !== null, "subprotocol foxglove.sdk.v1 accepted",
          b.ws.protocol);
  b.client.close();
  const c = h.connect(console_.url, ["chat.v1"]);
  await h.until(() => c.error || c.closed, 5000, "the refusal of a client without our subprotocol");
  h.check(c.serverInfo === null, "a client offering neither subprotocol is refused");

  // 3. A camera frame, its annotations at the same time, telemetry advancing, the other channels.
  // A frame's detections come after it, so the first frame has no tag outline yet: the frame
  // checked is the first one with a tag (text) in its annotations.
  let frame = null;
  await h.until(() => {
    const annotations = a.of("/robot/camera/annotations");
    for (const image of a.of("/robot/camera")) {
      const pair = annotations.find((x) => x.timestamp === image.timestamp && x.json.texts.length > 0);
      if (pair) return (frame = { image, annotations: pair });
    }
    return null;
  }, 10000, "a camera frame and its annotations with a tag");
  const jpeg = Buffer.from(frame.image.json.data, "base64");
  h.check(frame.image.json.format === "jpeg" && jpeg[0] === 0xff && jpeg[1] === 0xd8,
          "the camera frame decodes to a JPEG", `${jpeg.length} bytes`);
  const stamp = frame.image.json.timestamp;
  h.check(BigInt(stamp.sec) * 1000000000n + BigInt(stamp.nsec) === frame.image.timestamp,
          "the frame's timestamp is its message time");
  const types = (annotations) => JSON.stringify(annotations.json.points.map((p) => p.type).sort());
  const red = frame.annotations.json.points.filter((p) => p.type === 2 && p.outline_color.r === 1);
  h.check(red.length === 1 && frame.annotations.json.points.some((p) => p.type === 4),
          "annotations: tag outline (red LINE_LOOP) and centre line (LINE_LIST)", types(frame.annotations));
  h.check(frame.annotations.json.texts.length === 1 && frame.annotations.json.texts[0].text === "tag 0",
          "annotations: the tag's id as text", JSON.stringify(frame.annotations.json.texts));
  const times = await h.until(() => {
    const t = a.of("/robot/telemetry").map((m) => m.json.robot_time_us);
    return t.length >= 5 && t;
  }, 5000, "five telemetry messages");
  h.check(times.every((t, i) => i === 0 || t > times[i - 1]), "telemetry advances", times.slice(0, 5).join(" "));
  await h.until(() => a.of("/console/command").length > 0 && a.of("/robot/log").length > 0 &&
                      a.of("/console/link").some((m) => m.json.session_up), 10000, "commands, events and the link");
  h.check(a.of("/console/command").some((m) => m.json.kind === "drive"), "the script's drives are on /console/command");
  h.check(a.of("/robot/pose").length > 0 && a.of("/robot/pose")[0].json.child_frame_id === "base_link",
          "the pose is a FrameTransform to base_link");
  h.check(a.of("/server/detections").length > 0, "detections arrive");
  // Once the pickup runs, its target size is known and the target box (LINE_LOOP) is drawn too.
  const boxed = await h.until(() => a.of("/robot/camera/annotations").find((x) => types(x) === "[2,2,4]"), 15000,
                              "annotations with the pickup's target box");
  const box = boxed.json.points.find((p) => p.type === 2 && p.outline_color.g > 0.5);
  const side = box ? box.points[1].x - box.points[0].x : 0;
  h.check(side === 80, "the target box is the pickup's target size (80 px in the 160 px view)", side);

  // 4. Our foxglove.* schemas say nothing Foxglove's own do not.
  for (const channel of a.channels.filter((x) => x.schemaName.startsWith("foxglove."))) {
    const theirs = foxgloveSchemas[channel.schemaName.slice("foxglove.".length)];
    const difference = theirs ? schemaDifference(JSON.parse(channel.schema), theirs, channel.schemaName) : "missing";
    h.check(difference === null, `${channel.schemaName} agrees with @foxglove/schemas`, difference);
  }

  // 5. Every topic and field the checked-in layout shows is one the console serves.
  const layout = JSON.parse(fs.readFileSync(path.join(__dirname, "..", "..", "..", "docs", "foxglove-layout.json"), "utf8"));
  const shown = [];
  for (const [id, config] of Object.entries(layout.configById)) {
    if (id.startsWith("Image!")) shown.push(config.imageMode.imageTopic, ...Object.keys(config.imageMode.annotations));
    if (id.startsWith("Plot!") || id.startsWith("StateTransitions!")) shown.push(...config.paths.map((p) => p.value));
    if (id.startsWith("RosOut!")) shown.push(config.topicToRender);
  }
  const schemaOf = Object.fromEntries(a.channels.map((x) => [x.topic, JSON.parse(x.schema)]));
  const missing = shown.filter((pathText) => {
    const topic = Object.keys(schemaOf).filter((t) => pathText === t || pathText.startsWith(t + "."))
                                       .sort((x, y) => y.length - x.length)[0];
    if (!topic) return true;
    let schema = schemaOf[topic];
    for (const field of pathText.slice(topic.length + 1).split(".").filter(Boolean)) {
      schema = schema.properties?.[field];
      if (!schema) return true;
    }
    return false;
  });
  h.check(shown.length > 10 && missing.length === 0, "docs/foxglove-layout.json shows only served topics and fields",
          missing.join(" "));

  // 6. The script ends; the recording holds what the live view showed.
  const code = await Promise.race([console_.done, h.sleep(30000).then(() => "timeout")]);
  h.check(code === 0, "the script passed and the console exited 0", code);
  a.client.close();
  await fake.stop();
  const mcap = readMcap(recording);
  h.check(mcap.done, "the recording ends with a valid footer");
  const live = a.channels.map((x) => ({ topic: x.topic, encoding: x.encoding, schemaName: x.schemaName,
                                        schemaEncoding: x.schemaEncoding, schema: x.schema }));
  h.check(JSON.stringify(mcap.channels) === JSON.stringify(live),
          "the recording has the live view's channels and schemas, byte for byte");
  const recordedImages = mcap.messages.get("/robot/camera") ?? [];
  const recordedAnnotations = mcap.messages.get("/robot/camera/annotations") ?? [];
  h.check(recordedImages.length > 0 && recordedAnnotations.length === recordedImages.length &&
          recordedImages.every((image, i) => JSON.stringify(image.timestamp) ===
                                             JSON.stringify(recordedAnnotations[i].points[0]?.timestamp)),
          "every recorded frame has its annotations at its time",
          `${recordedImages.length} frames, ${recordedAnnotations.length} annotations`);
  const report = JSON.parse(fs.readFileSync(path.join(work, "live.json"), "utf8"));
  h.check(report.foxglove.clients_accepted === 2 && report.foxglove.handshakes_refused === 1,
          "the report counts two clients and one refusal", JSON.stringify(report.foxglove));
  h.finish();
}

main().catch((error) => {
  console.log("FAIL: " + error.message);
  process.exit(1);
});
