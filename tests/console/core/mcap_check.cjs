// Independent check of a fogbot MCAP recording with @mcap/core (Foxglove's reader):
//   node mcap_check.cjs FILE [--min-messages N] [--require-topic TOPIC]...
// Reads every record, checks that schemas are JSON Schemas, channels JSON-encoded and bound to a
// known schema, every message parses as JSON, camera frames are foxglove.CompressedImage with
// base64 JPEG data, sequences count up per channel and the file ends with a valid footer.
const fs = require("fs");
const { McapStreamReader } = require("@mcap/core");

function fail(message) {
  console.error("mcap_check: FAIL: " + message);
  process.exit(1);
}

const args = process.argv.slice(2);
if (args.length < 1) fail("usage: node mcap_check.cjs FILE [--min-messages N] [--require-topic T]");
const file = args[0];
let minMessages = 1;
const requiredTopics = [];
for (let i = 1; i < args.length; i++) {
  if (args[i] === "--min-messages") minMessages = Number(args[++i]);
  else if (args[i] === "--require-topic") requiredTopics.push(args[++i]);
  else fail("unknown argument " + args[i]);
}

const reader = new McapStreamReader({ validateCrcs: true });
reader.append(new Uint8Array(fs.readFileSync(file)));
const schemas = new Map();
const channels = new Map();
const sequences = new Map();
const perTopic = new Map();
let header = null, dataEnd = null, footer = null, messages = 0, images = 0;
const decoder = new TextDecoder();
for (let record; (record = reader.nextRecord()); ) {
  switch (record.type) {
    case "Header": header = record; break;
    case "Schema": {
      if (record.encoding !== "jsonschema") fail(`schema ${record.name}: encoding ${record.encoding}`);
      const schema = JSON.parse(decoder.decode(record.data));
      if (schema.type !== "object") fail(`schema ${record.name} is not an object schema`);
      schemas.set(record.id, record);
      break;
    }
    case "Channel":
      if (!schemas.has(record.schemaId)) fail(`channel ${record.topic}: unknown schema ${record.schemaId}`);
      if (record.messageEncoding !== "json") fail(`channel ${record.topic}: encoding ${record.messageEncoding}`);
      channels.set(record.id, record);
      break;
    case "Message": {
      const channel = channels.get(record.channelId);
      if (!channel) fail(`message on unknown channel ${record.channelId}`);
      const expected = sequences.get(record.channelId) ?? 0;
      if (record.sequence !== expected) fail(`${channel.topic}: sequence ${record.sequence}, expected ${expected}`);
      sequences.set(record.channelId, expected + 1);
      const message = JSON.parse(decoder.decode(record.data));
      const schemaName = schemas.get(channel.schemaId).name;
      if (schemaName === "foxglove.CompressedImage") {
        if (message.format !== "jpeg") fail("camera frame format " + message.format);
        const jpeg = Buffer.from(message.data, "base64");
        if (jpeg.length < 4 || jpeg[0] !== 0xff || jpeg[1] !== 0xd8) fail("camera data is not a JPEG");
        if (typeof message.timestamp?.sec !== "number" || typeof message.timestamp?.nsec !== "number")
          fail("camera timestamp missing");
        images++;
      }
      perTopic.set(channel.topic, (perTopic.get(channel.topic) ?? 0) + 1);
      messages++;
      break;
    }
    case "DataEnd": dataEnd = record; break;
    case "Footer": footer = record; break;
    default: break;
  }
}
if (!reader.done()) fail("the file does not end with a complete footer and magic");
if (!header) fail("no Header record");
if (!dataEnd) fail("no DataEnd record");
if (!footer) fail("no Footer record");
if (messages < minMessages) fail(`${messages} messages, expected at least ${minMessages}`);
for (const topic of requiredTopics) {
  if (!perTopic.get(topic)) fail("no message on " + topic);
}
console.log(JSON.stringify({ ok: true, library: header.library, schemas: schemas.size,
                             channels: channels.size, messages, images,
                             topics: Object.fromEntries(perTopic) }));
