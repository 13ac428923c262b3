// Shared pieces of the Foxglove system tests: the fake server and fogbot-console as child processes,
// Foxglove WebSocket clients (@foxglove/ws-protocol over Node's WebSocket), and a tally of checks.
// Every wait has a time-out; nothing here sleeps for correctness.
const { spawn, spawnSync, execFileSync } = require("child_process");
const fs = require("fs");
const path = require("path");

// Node 20 has its WebSocket client behind a flag (Node 22 has it by default): run again with it.
if (typeof WebSocket === "undefined") {
  if (process.execArgv.includes("--experimental-websocket")) {
    console.error("this Node.js has no WebSocket client (Node 20.10 or later is needed)");
    process.exit(1);
  }
  const again = spawnSync(process.execPath, ["--experimental-websocket", ...process.argv.slice(1)], { stdio: "inherit" });
  process.exit(again.status ?? 1);
}

const { FoxgloveClient } = require("@foxglove/ws-protocol");

let failures = 0;
function check(ok, what, detail) {
  if (ok) {
    console.log("ok: " + what);
  } else {
    failures++;
    console.log("FAIL: " + what + (detail === undefined ? "" : ": " + detail));
  }
  return ok;
}
function finish() {
  console.log(failures + " failure(s)");
  process.exit(failures === 0 ? 0 : 1);
}

function args() {
  const [bin, tbin, work] = process.argv.slice(2);
  if (!bin || !tbin || !work) {
    console.error("usage: node TEST.cjs BIN_DIR TEST_BIN_DIR WORK_DIR");
    process.exit(2);
  }
  fs.rmSync(work, { recursive: true, force: true });
  fs.mkdirSync(work, { recursive: true });
  return { bin, tbin, work };
}

const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

// Resolves with what `poll` returns once it is truthy; rejects after timeoutMs.
async function until(poll, timeoutMs, what) {
  const deadline = Date.now() + timeoutMs;
  for (;;) {
    const value = poll();
    if (value) return value;
    if (Date.now() > deadline) throw new Error("timed out waiting for " + what);
    await sleep(20);
  }
}

function keygen(bin, work, id = 2001) {
  const file = path.join(work, `op${id}.key`);
  execFileSync(path.join(bin, "fogbot-keygen"), ["--id", String(id), "--role", "operator", "--out", file]);
  return file;
}

function exited(child) {
  return new Promise((resolve) => {
    if (child.exitCode !== null || child.signalCode !== null) resolve(child.exitCode);
    else child.on("exit", (code) => resolve(code));
  });
}

async function startFake(tbin, work, name, key, extra = []) {
  const portFile = path.join(work, name + ".port");
  const report = path.join(work, name + ".fake.json");
  const err = fs.openSync(path.join(work, name + ".fake.err"), "w");
  const child = spawn(path.join(tbin, "fogbot_console_fake_server"),
                      ["--key", key, "--port-file", portFile, "--report", report, ...extra],
                      { stdio: ["ignore", "ignore", err] });
  const port = await until(() => fs.existsSync(portFile) && fs.readFileSync(portFile, "utf8").trim(), 5000,
                           "the fake server's port");
  return {
    port: Number(port),
    async stop() {
      child.kill("SIGTERM");
      await exited(child);
      return JSON.parse(fs.readFileSync(report, "utf8"));
    },
  };
}

// Starts fogbot-console with `flags` and waits for its Foxglove address on stderr.
async function startConsole(bin, work, name, flags) {
  const child = spawn(path.join(bin, "fogbot-console"), flags, { stdio: ["ignore", "pipe", "pipe"] });
  let stderr = "", stdout = "";
  child.stderr.on("data", (d) => { stderr += d; });
  child.stdout.on("data", (d) => { stdout += d; });
  const done = exited(child).then((code) => {
    fs.writeFileSync(path.join(work, name + ".err"), stderr);
    return code;
  });
  const url = await until(() => {
    const m = /Foxglove live view on (ws:\/\/[0-9.]+:[0-9]+)/.exec(stderr);
    if (!m && child.exitCode !== null) throw new Error(name + " exited early:\n" + stderr);
    return m && m[1];
  }, 10000, name + "'s Foxglove address");
  return { url, child, done, stderr: () => stderr, stdout: () => stdout };
}

// A Foxglove client on `url` offering `protocols`; collects what the server sends.
function connect(url, protocols = [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) {
  const ws = new WebSocket(url, protocols);
  const client = new FoxgloveClient({ ws });
  const state = { ws, client, serverInfo: null, channels: [], statuses: [], bySub: new Map(), messages: new Map(),
                  error: null, closed: false };
  client.on("serverInfo", (info) => { state.serverInfo = info; });
  client.on("advertise", (channels) => { state.channels.push(...channels); });
  client.on("status", (status) => { state.statuses.push(status); });
  client.on("error", (error) => { state.error = error; });
  client.on("close", () => { state.closed = true; });
  client.on("message", ({ subscriptionId, timestamp, data }) => {
    const channel = state.bySub.get(subscriptionId);
    if (!channel) return;
    const bytes = new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
    const list = state.messages.get(channel.topic) ?? [];
    list.push({ timestamp, json: JSON.parse(new TextDecoder().decode(bytes)) });
    state.messages.set(channel.topic, list);
  });
  state.subscribeAll = () => {
    for (const channel of state.channels) state.bySub.set(client.subscribe(channel.id), channel);
  };
  state.of = (topic) => state.messages.get(topic) ?? [];
  return state;
}

module.exports = { check, finish, args, sleep, until, keygen, exited, startFake, startConsole, connect, FoxgloveClient };
